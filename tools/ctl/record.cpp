#include "tools/ctl/record.h"

#include <chrono>
#include <cstdio>
#include <optional>

#include "daemon/bus/messages.h"
#include "sensors/csv/csv_table.h"
#include "tools/ctl/recorder.h"

namespace twinspin::ctl {

namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

}  // namespace

int record(const bus::BusOptions& o, const RecordOptions& r, const std::atomic<bool>& stop) {
  std::optional<Recorder> rec;
  try {
    rec.emplace(r.prefix);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "twinspinctl record: %s\n", e.what());
    return 3;
  }
  const bus::DataDomain data(o, false);  // UDP (record.h)
  const bus::Participant& p = data.participant();
  // Deep histories (bus::kStreamRecordQos): a recorder briefly descheduled loses nothing.
  bus::Reader<twinspin_bus_SyncedSample> samples(p, data.samples, bus::kStreamRecordQos);
  bus::Reader<twinspin_bus_GnssSample> fixes(p, data.fixes, bus::kStreamRecordQos);
  bus::Reader<twinspin_bus_Health> health(p, data.health, bus::kStreamQos);
  bus::WaitSet ws(p);
  ws.attach(samples);
  ws.attach(fixes);
  ws.attach(health);
  const auto start = Clock::now();
  auto last_sample = start, last_progress = start;
  bool health_seen = false, ended = false;
  int code = 0;
  while (!stop.load()) {
    ws.wait(DDS_MSECS(100));
    health.take([&](const twinspin_bus_Health&) { health_seen = true; });
    const std::uint64_t before = rec->stats().samples + rec->stats().out_of_order;
    try {
      samples.take([&](const twinspin_bus_SyncedSample& m) { rec->sample(m); });
      fixes.take([&](const twinspin_bus_GnssSample& m) { rec->fix(m); });
    } catch (const std::exception& e) {
      std::fprintf(stderr, "twinspinctl record: %s\n", e.what());
      return 3;
    }
    if (rec->stats().samples + rec->stats().out_of_order > before) last_sample = Clock::now();
    if (rec->stats().samples == 0 && since(start) > r.timeout_s) {
      if (health_seen) {
        std::fprintf(stderr,
                     "twinspinctl record: twinspind on domain %d publishes Health but no samples on %s within "
                     "%.3g s: its publish.samples is false; set publish.samples: true in its config to record\n",
                     o.domain_id, samples.topic_name().c_str(), r.timeout_s);
        return 1;
      }
      std::fprintf(stderr, "twinspinctl record: nothing on %s (domain %d) within %.3g s: is twinspind running?\n",
                   samples.topic_name().c_str(), o.domain_id, r.timeout_s);
      return 2;
    }
    if (r.duration_s > 0.0 && rec->duration_s() >= r.duration_s) break;
    if (rec->stats().samples > 0 && since(last_sample) > r.timeout_s) {
      ended = true;  // the daemon's data ended (a replay, a simulated run) or it stopped
      break;
    }
    if (r.progress && since(last_progress) >= 0.5) {
      last_progress = Clock::now();
      const RecordStats& s = rec->stats();
      std::fprintf(stderr, "\rrecording %s: %llu samples, t %.1f s, %llu GNSS fixes, %llu lost   ", r.prefix.c_str(),
                   static_cast<unsigned long long>(s.samples), s.last_t, static_cast<unsigned long long>(s.fixes),
                   static_cast<unsigned long long>(s.lost));
    }
  }
  // What is still in the readers (Ctrl-C, the duration reached).
  samples.take([&](const twinspin_bus_SyncedSample& m) {
    if (r.duration_s <= 0.0 || rec->duration_s() < r.duration_s) rec->sample(m);
  });
  fixes.take([&](const twinspin_bus_GnssSample& m) {
    if (m.t <= rec->stats().last_t) rec->fix(m);
  });
  try {
    rec->close();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "twinspinctl record: %s\n", e.what());
    return 3;
  }
  if (r.progress) std::fprintf(stderr, "\n");
  const RecordStats& s = rec->stats();
  std::printf("recorded %s, %s: %s%s\n", rec->samples_path().c_str(), rec->gnss_path().c_str(), rec->summary().c_str(),
              ended ? "; the daemon's samples ended" : "");
  if (s.lost > 0 || s.out_of_order > 0) code = 1;
  return code;
}

}  // namespace twinspin::ctl
