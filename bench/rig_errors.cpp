// bench/rig_errors: what the real-rig errors of MODEL.md §11 (gyro g-sensitivity, IMU B's
// time offset) and the tables' micro-step ripple do to today's filter. Each condition is
// the paper scenario (MODEL.md §10) with one error added, simulated and filtered in memory
// (the estimator's defaults, as twinspin-replay without a config), over a few seeds. Prints
// per condition: the attitude errors after the run (RMS and worst over the seeds), the
// total attitude error angle, and the eps_a_z RMS for t >= 100 s.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "bench/support/simulated_runs.h"
#include "common/guarded_main.h"
#include "fusion/twin_estimator.h"

namespace twinspin {
namespace {

constexpr double kDph = kDeg / 3600.0;  // rad/s per deg/h

struct Condition {
  std::string name;
  std::function<void(sim::SimOptions&)> apply;
};

struct RunResult {
  double att_err[3] = {};  // heading, pitch, roll after the run, rad
  double total = 0.0;      // rotation angle between estimated and true attitude, rad
  double eps_a_z_sq = 0.0;
  std::size_t eps_n = 0;
};

RunResult run_one(const sim::SimOptions& so) {
  sim::RigSimulator rig(so);
  TwinEstimator est(EstimatorOptions{});
  SyncedSample s;
  TruthRow tr;
  Estimate e;
  RunResult r;
  while (rig.next(s, tr)) {
    est.process(s, e);
    if (tr.t >= 100.0) {
      r.eps_a_z_sq += std::pow(e.x(state::kEpsA + 2) - tr.bias_a(2), 2);
      ++r.eps_n;
    }
  }
  r.att_err[0] = wrap_pi(e.euler.heading - tr.euler.heading);
  r.att_err[1] = wrap_pi(e.euler.pitch - tr.euler.pitch);
  r.att_err[2] = wrap_pi(e.euler.roll - tr.euler.roll);
  r.total = e.q_b_n.angularDistance(tr.q_b_n);
  return r;
}

std::vector<Condition> all_conditions() {
  auto ripple = [](double deg, double hz) {
    return [=](sim::SimOptions& o) {
      o.table_ripple_amplitude = deg * kDeg;
      o.table_ripple_frequency = hz;
    };
  };
  return {
      {"none", [](sim::SimOptions&) {}},
      {"tau 1ms", [](sim::SimOptions& o) { o.time_offset_b = 1e-3; }},
      {"G 0.005", [](sim::SimOptions& o) { o.gyro_g_sensitivity_sigma = 0.005 * sim::kDpsPerG; }},
      {"G 0.02", [](sim::SimOptions& o) { o.gyro_g_sensitivity_sigma = 0.02 * sim::kDpsPerG; }},
      {"ripple 0.01@40", ripple(0.01, 40.0)},
      {"ripple 0.05@40", ripple(0.05, 40.0)},
      {"ripple 0.1@40", ripple(0.1, 40.0)},
      {"ripple 0.2@40", ripple(0.2, 40.0)},
      {"ripple 0.05@10", ripple(0.05, 10.0)},
      {"ripple 0.2@10", ripple(0.2, 10.0)},
      {"ripple 0.05@150", ripple(0.05, 150.0)},
      {"realistic", [](sim::SimOptions& o) { sim::apply_rig_preset(o, sim::RigPreset::kRealistic); }},
  };
}

int run(int argc, char** argv) {
  CLI::App app{
      "The real-rig errors of MODEL.md §11 and the table ripple against today's filter: the paper scenario\n"
      "(MODEL.md §10) with one error at a time. Prints attitude errors after the run (deg) and eps_a_z RMS (deg/h)."};
  int seeds = 3, threads = 1;
  double duration = 3600.0;
  std::vector<std::string> only;
  bool per_seed = false;
  app.add_option("--seeds", seeds, "runs per condition (seeds 1..N), default 3")->check(CLI::PositiveNumber);
  app.add_option("--duration", duration, "run length, s (default 3600)")->check(CLI::Range(700.0, 36000.0));
  app.add_option("--threads", threads, "worker threads (default 1)")->check(CLI::Range(1, 64));
  app.add_option("--only", only, "run only these conditions (names as in the table)");
  app.add_flag("--per-seed", per_seed, "also print each seed's total attitude error angle, deg");
  CLI11_PARSE(app, argc, argv);

  std::vector<Condition> conditions = all_conditions();
  if (!only.empty()) {
    std::erase_if(conditions,
                  [&](const Condition& c) { return std::find(only.begin(), only.end(), c.name) == only.end(); });
  }
  const int n = static_cast<int>(conditions.size());
  std::vector<std::vector<RunResult>> results(conditions.size(), std::vector<RunResult>(seeds));
  bench::for_each_seed(n * seeds, threads, "rig_errors", [&](int job) {
    const int c = job / seeds, seed = job % seeds;
    sim::SimOptions so;
    so.seed = static_cast<std::uint64_t>(seed) + 1;
    so.duration = duration;
    conditions[c].apply(so);
    results[c][seed] = run_one(so);
  });

  std::printf("paper scenario, %.0f s, %d seeds; attitude errors after the run, deg (RMS over seeds / worst)\n",
              duration, seeds);
  std::printf("%-16s %15s %15s %15s %15s %12s\n", "condition", "heading", "pitch", "roll", "total angle",
              "eps_a_z RMS");
  for (std::size_t c = 0; c < conditions.size(); ++c) {
    std::string line = fmt::format("{:<16}", conditions[c].name);
    auto column = [&](auto get) {
      double sq = 0.0, worst = 0.0;
      for (const RunResult& r : results[c]) {
        const double v = std::abs(get(r)) / kDeg;
        sq += v * v;
        worst = std::max(worst, v);
      }
      line += fmt::format(" {:>7.3f}/{:<7.3f}", std::sqrt(sq / seeds), worst);
    };
    column([](const RunResult& r) { return r.att_err[0]; });
    column([](const RunResult& r) { return r.att_err[1]; });
    column([](const RunResult& r) { return r.att_err[2]; });
    column([](const RunResult& r) { return r.total; });
    double sq = 0.0;
    std::size_t m = 0;
    for (const RunResult& r : results[c]) {
      sq += r.eps_a_z_sq;
      m += r.eps_n;
    }
    line += fmt::format(" {:>12.2f}", std::sqrt(sq / static_cast<double>(std::max<std::size_t>(m, 1))) / kDph);
    if (per_seed) {
      line += "   per seed:";
      for (const RunResult& r : results[c]) line += fmt::format(" {:.3g}", r.total / kDeg);
    }
    std::printf("%s\n", line.c_str());
  }
  return 0;
}

}  // namespace
}  // namespace twinspin

int main(int argc, char** argv) { return twinspin::guarded_main("bench_rig_errors", twinspin::run, argc, argv); }
