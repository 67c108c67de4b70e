// bench/tilt: the tilt (gravity) update and the Earth-rate update (docs/filter.md) against
// today's filter without them. Paper scenario (MODEL.md §10) with the motion continuing
// for --hours; a still vehicle pushed by a level acceleration (--push-mps2 for 60 s); a
// still vehicle with stopped tables and a common-mode gyro bias the gyro difference cannot
// see. All variants filter the same simulated stream (the estimator's defaults otherwise).
// Prints attitude errors (deg; RMS over the seeds and the worst).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "bench/support/simulated_runs.h"
#include "common/guarded_main.h"
#include "fusion/twin_estimator.h"

namespace twinspin {
namespace {

struct Variant {
  const char* name;
  bool gravity, earth_rate;
};
constexpr Variant kVariants[] = {
    {"without", false, false}, {"gravity", true, false}, {"earth_rate", false, true}, {"both", true, true}};
constexpr int kNV = 4;

// Errors of one variant on one seed, rad: at the checkpoints (heading, pitch, roll) and
// the largest tilt (|pitch|, |roll|) and heading error over a span.
struct Errors {
  std::vector<Euler> at;
  double max_tilt = 0.0;
  double max_heading = 0.0;
  double tilt_change = 0.0;  // largest tilt-error change from the reference time on
};

Euler errors_of(const Estimate& e, const TruthRow& tr) {
  return Euler{wrap_pi(e.euler.heading - tr.euler.heading), wrap_pi(e.euler.pitch - tr.euler.pitch),
               wrap_pi(e.euler.roll - tr.euler.roll)};
}

// Runs every variant over one simulated stream; checkpoints in s; the max errors count
// from span_from on, tilt_change against the error at span_from.
std::array<Errors, kNV> run(const sim::SimOptions& so, const std::vector<double>& checkpoints, double span_from) {
  std::vector<TwinEstimator> est;
  for (const Variant& v : kVariants) {
    EstimatorOptions o;
    o.gravity.enabled = v.gravity;
    o.earth_rate.enabled = v.earth_rate;
    est.emplace_back(o);
  }
  std::array<Errors, kNV> r;
  std::array<Euler, kNV> ref{};
  sim::RigSimulator rig(so);
  SyncedSample s;
  TruthRow tr;
  Estimate e;
  std::size_t next = 0;
  bool ref_set = false;
  while (rig.next(s, tr)) {
    std::size_t crossed = 0;  // checkpoints reached at this sample (equal times: each)
    while (next + crossed < checkpoints.size() && tr.t >= checkpoints[next + crossed]) ++crossed;
    for (int v = 0; v < kNV; ++v) {
      est[v].process(s, e);
      if (tr.t < span_from) continue;
      const Euler err = errors_of(e, tr);
      if (!ref_set) ref[v] = err;
      r[v].max_tilt = std::max({r[v].max_tilt, std::abs(err.pitch), std::abs(err.roll)});
      r[v].max_heading = std::max(r[v].max_heading, std::abs(err.heading));
      r[v].tilt_change =
          std::max({r[v].tilt_change, std::abs(err.pitch - ref[v].pitch), std::abs(err.roll - ref[v].roll)});
      for (std::size_t c = 0; c < crossed; ++c) r[v].at.push_back(err);
    }
    if (tr.t >= span_from) ref_set = true;
    next += crossed;
  }
  return r;
}

struct Stat {
  double rms = 0.0, worst = 0.0;
};
template <class F>
Stat stat(const std::vector<std::array<Errors, kNV>>& res, int v, F get) {
  Stat s;
  for (const auto& r : res) {
    const double x = std::abs(get(r[v])) / kDeg;
    s.rms += x * x;
    s.worst = std::max(s.worst, x);
  }
  s.rms = std::sqrt(s.rms / static_cast<double>(res.size()));
  return s;
}

template <class F>
void row(const std::vector<std::array<Errors, kNV>>& res, const std::string& name, F get) {
  std::string line = fmt::format("{:<34}", name);
  for (int v = 0; v < kNV; ++v) {
    const Stat s = stat(res, v, get);
    line += fmt::format(" {:>7.3f}/{:<7.3f}", s.rms, s.worst);
  }
  std::printf("%s\n", line.c_str());
}

void header(const std::string& title) {
  std::printf("\n%s\n%-34s", title.c_str(), "deg, RMS/worst over seeds");
  for (const Variant& v : kVariants) std::printf(" %15s", v.name);
  std::printf("\n");
}

int run_bench(int argc, char** argv) {
  CLI::App app{
      "The tilt and Earth-rate updates against the filter without them (docs/filter.md): attitude errors, deg,\n"
      "RMS and worst over the seeds, on the paper scenario (motion continuing), a pushed still vehicle and a\n"
      "common-mode gyro bias with the tables stopped."};
  int seeds = 3, threads = 1;
  double hours = 6.0, push = 0.5, common_dps = 0.01;
  bool skip_paper = false;
  app.add_option("--seeds", seeds, "runs per scenario (seeds 1..N), default 3")->check(CLI::PositiveNumber);
  app.add_option("--hours", hours, "paper scenario length, h (default 6)")->check(CLI::Range(1.0, 24.0));
  app.add_option("--push-mps2", push, "level acceleration of the push scenario for 60 s, m/s^2 (default 0.5)")
      ->check(CLI::Range(0.0, 10.0));
  app.add_option("--common-bias-dps", common_dps, "common-mode gyro bias of the stopped-table case, deg/s (0.01)")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--threads", threads, "worker threads (default 1)")->check(CLI::Range(1, 64));
  app.add_flag("--skip-paper", skip_paper, "only the push and common-bias scenarios");
  CLI11_PARSE(app, argc, argv);

  const double duration = hours * 3600.0;
  std::vector<std::array<Errors, kNV>> paper(seeds), pushed(seeds), common(seeds);
  const int scenarios = skip_paper ? 2 : 3;
  bench::for_each_seed(scenarios * seeds, threads, "tilt", [&](int job) {
    const int kind = job / seeds + (skip_paper ? 1 : 0), seed = job % seeds;
    sim::SimOptions so;
    so.seed = static_cast<std::uint64_t>(seed) + 1;
    if (kind == 0) {
      so.duration = duration;
      paper[seed] = run(so, {3600.0, duration}, 600.0);
    } else if (kind == 1) {
      // Still, then pushed level along the heading for 60 s (the velocity is held after).
      so.duration = 1200.0;
      so.profile.kind = sim::ProfileKind::kStill;
      so.profile.still_accel = push;
      so.profile.still_accel_start = 700.0;
      so.profile.still_accel_duration = 60.0;
      pushed[seed] = run(so, {760.0, 1200.0}, 690.0);
    } else {
      // Tables stopped at 0: a bias common to both IMUs in body axes cancels in the
      // difference; only an absolute reference (Earth rate while still) sees it.
      so.duration = 3600.0;
      so.profile.kind = sim::ProfileKind::kStill;
      so.table_a.kind = so.table_b.kind = motor::ModulationLaw::Kind::kStopped;
      // No other gyro error, no bias walk: the common bias alone.
      sim::ImuErrors ea, eb;
      ea.gyro_bias0 = eb.gyro_bias0 = Vec3(0.3, -0.5, 1.0) * (common_dps * kDeg);
      ea.accel_bias = Vec3(0.02, -0.03, 0.01);
      eb.accel_bias = Vec3(-0.01, 0.02, 0.03);
      so.imu_a_errors = ea;
      so.imu_b_errors = eb;
      so.delta = 0.0;
      so.theta = 0.0;
      common[seed] = run(so, {600.0, 3600.0}, 0.0);
    }
  });

  if (!skip_paper) {
    header(fmt::format("paper scenario, {:.3g} h, {} seeds", hours, seeds));
    row(paper, "heading at 1 h", [](const Errors& e) { return e.at[0].heading; });
    row(paper, "pitch at 1 h", [](const Errors& e) { return e.at[0].pitch; });
    row(paper, "roll at 1 h", [](const Errors& e) { return e.at[0].roll; });
    row(paper, fmt::format("heading at {:.3g} h", hours), [](const Errors& e) { return e.at[1].heading; });
    row(paper, fmt::format("pitch at {:.3g} h", hours), [](const Errors& e) { return e.at[1].pitch; });
    row(paper, fmt::format("roll at {:.3g} h", hours), [](const Errors& e) { return e.at[1].roll; });
    row(paper, "largest |pitch|, |roll| in motion", [](const Errors& e) { return e.max_tilt; });
  }
  header(fmt::format("still, pushed at {:.3g} m/s^2 for 60 s from 700 s, {} seeds", push, seeds));
  row(pushed, "tilt change from 690 s on (max)", [](const Errors& e) { return e.tilt_change; });
  row(pushed, "pitch at 760 s (push end)", [](const Errors& e) { return e.at[0].pitch; });
  row(pushed, "pitch at 1200 s", [](const Errors& e) { return e.at[1].pitch; });
  header(fmt::format("still, tables stopped, common bias {:.3g} deg/s, {} seeds", common_dps, seeds));
  row(common, "heading at 600 s", [](const Errors& e) { return e.at[0].heading; });
  row(common, "heading at 3600 s", [](const Errors& e) { return e.at[1].heading; });
  row(common, "largest |pitch|, |roll|", [](const Errors& e) { return e.max_tilt; });
  return 0;
}

}  // namespace
}  // namespace twinspin

int main(int argc, char** argv) { return twinspin::guarded_main("bench_tilt", twinspin::run_bench, argc, argv); }
