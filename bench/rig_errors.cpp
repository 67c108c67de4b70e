// bench/rig_errors: what the real-rig errors of MODEL.md §11 (gyro g-sensitivity, IMU B's
// time offset) and the tables' micro-step ripple do to the filter, with and without its
// states for them (filter.rig_errors). Each condition is the paper scenario (MODEL.md §10)
// with one error added, simulated and filtered in memory (the estimator's defaults, as
// twinspin-replay without a config, with rig_errors as the filter column says), over a few
// seeds. Prints per condition and filter: the attitude errors after the run (RMS and worst
// over the seeds), the total attitude error angle, the eps_a_z RMS for t >= 100 s, the
// error of the time-offset estimate at the end and the NEES of the model states at the end
// (mean over the seeds; 27 or 46 expected).
#include <algorithm>
#include <array>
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
#include "sensors/truth_state.h"
#include "tests/support/consistency.h"

namespace twinspin {
namespace {

constexpr double kDph = kDeg / 3600.0;  // rad/s per deg/h

struct Condition {
  std::string name;
  std::function<void(sim::SimOptions&)> apply;
};

// The state groups of the NEES breakdown (--nees-groups): name, first state, size.
struct StateGroup {
  const char* name;
  int begin, size;
};
constexpr std::array<StateGroup, 9> kGroups = {{{"phi", state::kPhiA, 2},
                                                {"C_A", state::kCA, 9},
                                                {"eps_A", state::kEpsA, 3},
                                                {"C_B", state::kCB, 9},
                                                {"eps_B", state::kEpsB, 3},
                                                {"delta", state::kDelta, 1},
                                                {"G_A", state::kGA, 9},
                                                {"G_B", state::kGB, 9},
                                                {"tau", state::kTau, 1}}};

struct RunResult {
  double att_err[3] = {};  // heading, pitch, roll after the run, rad
  double total = 0.0;      // rotation angle between estimated and true attitude, rad
  double eps_a_z_sq = 0.0;
  std::size_t eps_n = 0;
  double tau_err = 0.0;                             // tau^ - tau at the end, s (0 without the states)
  double nees = 0.0;                                // NEES of the model states at the end
  std::array<double, kGroups.size()> group_nees{};  // each group's own (marginal) NEES at the end
};

RunResult run_one(const sim::SimOptions& so, bool rig_errors) {
  sim::RigSimulator rig(so);
  EstimatorOptions eo;
  eo.filter.rig_errors = rig_errors;
  TwinEstimator est(eo);
  SyncedSample s;
  TruthRow tr;
  Estimate e;
  RunResult r;
  std::vector<TruthRow> recent;  // the truth rows of the filter's lag
  while (rig.next(s, tr)) {
    est.process(s, e);
    recent.push_back(tr);
    if (recent.size() > est.lag() + 1) recent.erase(recent.begin());
    if (tr.t >= 100.0) {
      r.eps_a_z_sq += std::pow(e.x(state::kEpsA + 2) - tr.bias_a(2), 2);
      ++r.eps_n;
    }
  }
  r.att_err[0] = wrap_pi(e.euler.heading - tr.euler.heading);
  r.att_err[1] = wrap_pi(e.euler.pitch - tr.euler.pitch);
  r.att_err[2] = wrap_pi(e.euler.roll - tr.euler.roll);
  r.total = e.q_b_n.angularDistance(tr.q_b_n);
  const TruthRow& at_filter = recent.front();
  const StateVec err = est.bank().model_state() - true_state(at_filter, rig.constants());
  r.tau_err = rig_errors ? err(state::kTau) : 0.0;
  r.nees = testing::nees_model(est, at_filter, rig.constants());
  const FilterMat P = est.bank().covariance();
  for (std::size_t g = 0; g < kGroups.size(); ++g) {
    const StateGroup& sg = kGroups[g];
    if (sg.begin >= testing::model_dof(est.bank().filter_options())) continue;
    const Eigen::VectorXd eg = err.segment(sg.begin, sg.size);
    r.group_nees[g] = eg.dot(P.block(sg.begin, sg.begin, sg.size, sg.size).ldlt().solve(eg));
  }
  return r;
}

// The part of G_A, G_B that the gyro difference cannot see (MODEL.md §11, end), k E in
// both, removed from the seed's draw: what the filter does with the rest.
void without_common_part(sim::SimOptions& o) {
  const sim::RigSimulator draw(o);
  Mat3 G_a = draw.constants().gs_a.value_or(Mat3::Zero()), G_b = draw.constants().gs_b.value_or(Mat3::Zero());
  const double k = (G_a.trace() + G_b.trace()) / 6.0;
  G_a.diagonal().array() -= k;
  G_b.diagonal().array() -= k;
  o.gyro_g_sensitivity_a = G_a;
  o.gyro_g_sensitivity_b = G_b;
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
      {"G 0.005", [](sim::SimOptions& o) { o.gyro_g_sensitivity_sigma = 0.005 * kDpsPerG; }},
      {"G 0.02", [](sim::SimOptions& o) { o.gyro_g_sensitivity_sigma = 0.02 * kDpsPerG; }},
      {"G 0.05", [](sim::SimOptions& o) { o.gyro_g_sensitivity_sigma = 0.05 * kDpsPerG; }},
      {"ripple 0.01@40", ripple(0.01, 40.0)},
      {"ripple 0.05@40", ripple(0.05, 40.0)},
      {"ripple 0.1@40", ripple(0.1, 40.0)},
      {"ripple 0.2@40", ripple(0.2, 40.0)},
      {"ripple 0.05@10", ripple(0.05, 10.0)},
      {"ripple 0.2@10", ripple(0.2, 10.0)},
      {"ripple 0.05@150", ripple(0.05, 150.0)},
      {"realistic", [](sim::SimOptions& o) { sim::apply_rig_preset(o, sim::RigPreset::kRealistic); }},
      {"realistic-kE",
       [](sim::SimOptions& o) {
         sim::apply_rig_preset(o, sim::RigPreset::kRealistic);
         without_common_part(o);
       }},
  };
}

// Each group's marginal NEES e_g^T P_gg^-1 e_g, the mean over the seeds and its 95 % band
// (chi2 of size x seeds / seeds).
void print_group_nees(const std::vector<Condition>& conditions, const std::vector<bool>& variants,
                      const std::vector<std::vector<RunResult>>& results, int seeds) {
  std::printf("\nNEES of each state group at the end, mean over %d seeds [95 %% band]\n", seeds);
  for (std::size_t cv = 0; cv < results.size(); ++cv) {
    const bool rig = variants[cv % variants.size()];
    std::string line = fmt::format("{:<16} {:<8}", conditions[cv / variants.size()].name, rig ? "rig" : "thesis27");
    for (std::size_t g = 0; g < kGroups.size(); ++g) {
      if (!rig && kGroups[g].begin >= state::kNThesis) continue;
      double mean = 0.0;
      for (const RunResult& r : results[cv]) mean += r.group_nees[g] / seeds;
      const testing::MeanChi2Band band = testing::mean_chi2_band(kGroups[g].size, seeds);
      line += fmt::format("  {} {:.1f} [{:.1f}..{:.1f}]", kGroups[g].name, mean, band.lo, band.hi);
    }
    std::printf("%s\n", line.c_str());
  }
}

int run(int argc, char** argv) {
  CLI::App app{
      "The real-rig errors of MODEL.md §11 and the table ripple against the filter with and without its states\n"
      "for them: the paper scenario (MODEL.md §10) with one error at a time. Prints attitude errors after the run\n"
      "(deg), eps_a_z RMS (deg/h), the time-offset estimate's error (ms) and the NEES of the model states at the end.\n"
      "realistic-kE: the realistic rig without the part of G common to both IMUs (k E), which the gyro\n"
      "difference cannot see (MODEL.md §11)."};
  int seeds = 3, threads = 1;
  double duration = 3600.0;
  std::vector<std::string> only;
  bool per_seed = false, nees_groups = false;
  std::string filters = "both";
  app.add_option("--seeds", seeds, "runs per condition (seeds 1..N), default 3")->check(CLI::PositiveNumber);
  app.add_option("--duration", duration, "run length, s (default 3600)")->check(CLI::Range(700.0, 36000.0));
  app.add_option("--threads", threads, "worker threads (default 1)")->check(CLI::Range(1, 64));
  app.add_option("--only", only, "run only these conditions (names as in the table)");
  app.add_flag("--per-seed", per_seed, "also print each seed's total attitude error angle, deg");
  app.add_flag("--nees-groups", nees_groups,
               "also print each state group's own NEES at the end (mean over the seeds, against its size)");
  app.add_option("--filter", filters,
                 "thesis27 (rig_errors false), rig (the MODEL.md §11 states, the default config) or both (default)")
      ->check(CLI::IsMember({"thesis27", "rig", "both"}));
  CLI11_PARSE(app, argc, argv);

  std::vector<Condition> conditions = all_conditions();
  if (!only.empty()) {
    std::erase_if(conditions,
                  [&](const Condition& c) { return std::find(only.begin(), only.end(), c.name) == only.end(); });
  }
  std::vector<bool> variants;  // rig_errors per filter column
  if (filters != "rig") variants.push_back(false);
  if (filters != "thesis27") variants.push_back(true);
  const int n = static_cast<int>(conditions.size() * variants.size());
  std::vector<std::vector<RunResult>> results(static_cast<std::size_t>(n), std::vector<RunResult>(seeds));
  bench::for_each_seed(n * seeds, threads, "rig_errors", [&](int job) {
    const int cv = job / seeds, seed = job % seeds;
    const std::size_t c = static_cast<std::size_t>(cv) / variants.size();
    sim::SimOptions so;
    so.seed = static_cast<std::uint64_t>(seed) + 1;
    so.duration = duration;
    conditions[c].apply(so);
    results[cv][seed] = run_one(so, variants[static_cast<std::size_t>(cv) % variants.size()]);
  });

  std::printf("paper scenario, %.0f s, %d seeds; attitude errors after the run, deg (RMS over seeds / worst)\n",
              duration, seeds);
  std::printf("%-16s %-8s %15s %15s %15s %15s %12s %15s %7s\n", "condition", "filter", "heading", "pitch", "roll",
              "total angle", "eps_a_z RMS", "tau err ms", "NEES");
  for (std::size_t cv = 0; cv < results.size(); ++cv) {
    const std::size_t c = cv / variants.size();
    const bool rig = variants[cv % variants.size()];
    std::string line = fmt::format("{:<16} {:<8}", conditions[c].name, rig ? "rig" : "thesis27");
    auto column = [&](auto get) {
      double sq = 0.0, worst = 0.0;
      for (const RunResult& r : results[cv]) {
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
    double sq = 0.0, tau_sq = 0.0, tau_worst = 0.0, nees = 0.0;
    std::size_t m = 0;
    for (const RunResult& r : results[cv]) {
      sq += r.eps_a_z_sq;
      m += r.eps_n;
      tau_sq += r.tau_err * r.tau_err;
      tau_worst = std::max(tau_worst, std::abs(r.tau_err));
      nees += r.nees / seeds;
    }
    line += fmt::format(" {:>12.2f}", std::sqrt(sq / static_cast<double>(std::max<std::size_t>(m, 1))) / kDph);
    line += fmt::format(" {:>7.4f}/{:<7.4f} {:>7.1f}", std::sqrt(tau_sq / seeds) * 1e3, tau_worst * 1e3, nees);
    if (per_seed) {
      line += "   per seed:";
      for (const RunResult& r : results[cv]) line += fmt::format(" {:.3g}", r.total / kDeg);
    }
    std::printf("%s\n", line.c_str());
  }
  if (nees_groups) print_group_nees(conditions, variants, results, seeds);
  return 0;
}

}  // namespace
}  // namespace twinspin

int main(int argc, char** argv) { return twinspin::guarded_main("bench_rig_errors", twinspin::run, argc, argv); }
