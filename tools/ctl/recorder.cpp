#include "tools/ctl/recorder.h"

#include <fmt/format.h>

#include "daemon/bus/messages.h"

namespace twinspin::ctl {

Recorder::Recorder(const std::string& prefix)
    : samples_path_(prefix + ".samples.csv"),
      gnss_path_(prefix + ".gnss.csv"),
      samples_(samples_path_),
      gnss_(gnss_path_) {}

void Recorder::sample(const twinspin_bus_SyncedSample& m) {
  RecordStats& s = stats_;
  if (s.samples > 0) {
    if (m.seq <= last_seq_ || !(m.t > s.last_t)) {
      ++s.out_of_order;
      return;
    }
    if (m.seq != last_seq_ + 1) {
      if (s.gaps == 0) s.first_gap_t = m.t;
      ++s.gaps;
      s.lost += m.seq - last_seq_ - 1;
    }
  } else {
    s.first_seq = m.seq;
    s.first_t = m.t;
  }
  samples_.write(bus::from_sample(m));
  last_seq_ = m.seq;
  s.last_t = m.t;
  ++s.samples;
}

void Recorder::fix(const twinspin_bus_GnssSample& m) {
  if (stats_.fixes > 0 && !(m.t > last_fix_t_)) {
    ++stats_.fixes_skipped;
    return;
  }
  gnss_.write(bus::from_gnss_sample(m));
  last_fix_t_ = m.t;
  ++stats_.fixes;
}

void Recorder::close() {
  samples_.close();
  gnss_.close();
}

std::string Recorder::summary() const {
  const RecordStats& s = stats_;
  std::string out = fmt::format("{} samples ({:.3f} s of sample time from t {:.3f} s, seq {}), {} GNSS fixes; ",
                                s.samples, duration_s(), s.first_t, s.first_seq, s.fixes);
  out += s.lost == 0
             ? "no sample lost"
             : fmt::format("{} samples LOST in {} gaps (the first at t {:.3f} s)", s.lost, s.gaps, s.first_gap_t);
  if (s.out_of_order > 0) out += fmt::format("; {} samples out of order not written", s.out_of_order);
  if (s.fixes_skipped > 0) out += fmt::format("; {} fixes out of order not written", s.fixes_skipped);
  return out;
}

}  // namespace twinspin::ctl
