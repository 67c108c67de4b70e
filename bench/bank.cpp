// bench/bank: the adaptive grid bank (MODEL.md §7) on the paper scenario (§10) against
// single EKFs with a fixed theta: right, a third, three times, zero. Prints a table (and
// --json): theta^ at 1000 s and at the end, RMS bias errors for t >= 100 s, attitude
// errors at the end, NEES of the combined estimate; then a run where theta_true steps
// from 3e-4 to 1.5e-3 deg/s^2/sqrt(Hz) halfway: how long theta^ takes to follow, with and
// without forgetting.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <Eigen/Cholesky>
#include <fmt/format.h>

#include "bench/support/scored_run.h"
#include "bench/support/simulated_runs.h"
#include "bench/support/table.h"
#include "common/guarded_main.h"
#include "fusion/twin_estimator.h"
#include "fusion/units.h"
#include "sensors/truth_state.h"
#include "tests/support/consistency.h"

namespace twinspin {
namespace {

using namespace state;

constexpr double kThetaUnit = kDeg;  // rad/s^2/sqrt(Hz) per °/s^2/sqrt(Hz)

struct Variant {
  std::string name;
  EstimatorOptions options;
};

struct RunResult : bench::Score {
  double theta_at[2] = {};  // theta^ at 1000 s and at the end
  double sigma_at[2] = {};  // sigma_theta there
  double nees = 0.0;        // sum of the combined estimate's NEES (every 100th step, t >= 100 s)
  std::size_t nees_n = 0;
  double follow_time = std::nan("");  // step scenario: s after the step until theta^ stays within 10 %
  double bias_sq_after = 0.0;         // step scenario: all six biases, t >= step + 300 s
  std::size_t bias_after_n = 0;
};

struct StepSpec {
  double time = std::numeric_limits<double>::infinity();  // s
  double theta_before = 0.0;
  double theta_after = 0.0;
};

RunResult run(const bench::SimulatedRun& d, const EstimatorOptions& o, const StepSpec& step) {
  TwinEstimator est(o);
  RunResult r;
  Estimate e;
  static_cast<bench::Score&>(r) = bench::run_and_score(est, d, e, [&](std::size_t k, const Estimate& ek) {
    const TruthRow& tr = d.truth[k];
    if (tr.t >= bench::kScoreFrom_s && k % 100 == 0 && k >= est.lag()) {
      r.nees += testing::nees_model(est, d.truth[k - est.lag()], d.constants);
      ++r.nees_n;
    }
    if (r.theta_at[0] == 0.0 && tr.t >= 1000.0) {
      r.theta_at[0] = ek.theta;
      r.sigma_at[0] = ek.sigma_theta;
    }
    if (std::isfinite(step.time) && tr.t >= step.time) {
      const double covered = (ek.theta - step.theta_before) / (step.theta_after - step.theta_before);
      if (std::isnan(r.follow_time) && covered >= 0.9) r.follow_time = tr.t - step.time;
      if (tr.t >= step.time + 300.0) {
        double sq[6] = {};
        bench::add_bias_errors(ek, tr, sq);
        for (double v : sq) r.bias_sq_after += v;
        r.bias_after_n += 6;
      }
    }
  });
  r.theta_at[1] = e.theta;
  r.sigma_at[1] = e.sigma_theta;
  return r;
}

using bench::rms_of;
using bench::Table;

// A per-run sum over the pooled per-run counts.
double pooled(const std::vector<RunResult>& rs, double RunResult::*sum, std::size_t RunResult::*count) {
  double s = 0;
  std::size_t n = 0;
  for (const auto& r : rs) {
    s += r.*sum;
    n += r.*count;
  }
  return s / static_cast<double>(n);
}

// Mean of theta^ at 1000 s (w = 0) or at the end (w = 1), in 1e-4 deg/s^2/sqrt(Hz).
double mean_theta_1e4(const std::vector<RunResult>& rs, int w) {
  double s = 0;
  for (const auto& r : rs) s += r.theta_at[w];
  return s / static_cast<double>(rs.size()) / kThetaUnit * 1e4;
}

}  // namespace
}  // namespace twinspin

namespace {

int run_main(int argc, char** argv) {
  using namespace twinspin;
  CLI::App app{
      "The grid bank over theta (MODEL.md §7) on the paper scenario (§10) against fixed-theta EKFs, and a\n"
      "theta step. Prints tables (theta in deg/s^2/sqrt(Hz), bias errors deg/h, attitude deg, times s);\n"
      "--json for programs. Exit codes: 0 done, 2 bad arguments."};
  int seeds = 10, step_seeds = 5, threads = 2;
  std::size_t bank_size = 16;
  double duration = 3600.0, theta_true_deg = 6e-4;
  bool json = false, skip_step = false, skip_own = false, skip_paper = false;
  app.add_option("--seeds", seeds, "Monte Carlo runs of the paper scenario (seeds 1..N), default 10")
      ->check(CLI::PositiveNumber);
  app.add_option("--step-seeds", step_seeds, "runs of the theta-step scenario, default 5")->check(CLI::PositiveNumber);
  app.add_option("--bank", bank_size, "filters in the bank M, default 16")->check(CLI::Range(2, 32));
  app.add_option("--duration", duration, "run length, s (default 3600)")->check(CLI::Range(1200.0, 36000.0));
  app.add_option("--theta", theta_true_deg, "true theta, deg/s^2/sqrt(Hz) (default 6e-4)")
      ->check(CLI::Range(1e-5, 3e-3));
  app.add_option("--threads", threads, "worker threads (default 2)")->check(CLI::Range(1, 64));
  app.add_flag("--skip-step", skip_step, "leave out the theta-step scenario");
  app.add_flag("--skip-paper", skip_paper, "leave out the paper scenario (the theta step only)");
  app.add_flag("--skip-own", skip_own, "leave out the bank linearised per filter");
  app.add_flag("--json", json, "print the results as one JSON object");
  CLI11_PARSE(app, argc, argv);

  const double theta_true = theta_true_deg * kThetaUnit;
  auto bank = [&](BankLinearisation lin, double forgetting) {
    EstimatorOptions o;
    o.bank.size = bank_size;
    o.bank.linearisation = lin;
    o.bank.forgetting_time = forgetting;
    return o;
  };
  auto ekf = [&](double theta) {
    EstimatorOptions o;
    o.filter.theta = theta;
    return o;
  };
  std::vector<Variant> variants = {{"bank", bank(BankLinearisation::kCombined, 0.0)}};
  if (!skip_own) variants.push_back({"bank-own", bank(BankLinearisation::kOwn, 0.0)});
  variants.push_back({"ekf-true", ekf(theta_true)});
  variants.push_back({"ekf-third", ekf(theta_true / 3.0)});
  variants.push_back({"ekf-3x", ekf(3.0 * theta_true)});
  variants.push_back({"ekf-zero", ekf(0.0)});

  std::string json_out;
  if (!skip_paper) {
    std::vector<std::vector<RunResult>> res(variants.size(), std::vector<RunResult>(seeds));
    bench::for_each_seed(seeds, threads, "bank", [&](int seed) {
      sim::SimOptions so;
      so.seed = static_cast<std::uint64_t>(seed) + 1;
      so.duration = duration;
      so.theta = theta_true;
      const bench::SimulatedRun d = bench::simulate(so);
      for (std::size_t v = 0; v < variants.size(); ++v) res[v][seed] = run(d, variants[v].options, StepSpec{});
    });

    Table t;
    for (const auto& v : variants) t.columns.push_back(v.name);
    const char* bias_names[6] = {"eps_a_x", "eps_a_y", "eps_a_z", "eps_b_x", "eps_b_y", "eps_b_z"};
    for (int i = 0; i < 6; ++i) {
      t.add(fmt::format("{} RMS t>=100s [deg/h]", bias_names[i]), res,
            [i](const std::vector<RunResult>& rs) { return bench::bias_rms(rs, i, 1) / kDph; });
    }
    t.add("all six biases RMS [deg/h]", res,
          [](const std::vector<RunResult>& rs) { return bench::bias_rms(rs, 0, 6) / kDph; });
    const char* att_names[3] = {"heading", "pitch", "roll"};
    for (int i = 0; i < 3; ++i) {
      t.add(fmt::format("{} err at end RMS [deg]", att_names[i]), res, [i](const std::vector<RunResult>& rs) {
        return rms_of(rs, [i](const RunResult& r) { return r.att_err[i] / kDeg; });
      });
    }
    const char* at_names[2] = {"1000s", "end"};
    for (int w = 0; w < 2; ++w) {
      t.add(fmt::format("theta^ at {} mean [1e-4]", at_names[w]), res,
            [w](const std::vector<RunResult>& rs) { return mean_theta_1e4(rs, w); });
      t.add(fmt::format("theta^ at {} RMS rel err [%]", at_names[w]), res,
            [w, theta_true](const std::vector<RunResult>& rs) {
              return 100.0 * rms_of(rs, [w, theta_true](const RunResult& r) {
                       return (r.theta_at[w] - theta_true) / theta_true;
                     });
            });
      t.add(fmt::format("theta^ at {} max rel err [%]", at_names[w]), res,
            [w, theta_true](const std::vector<RunResult>& rs) {
              double m = 0;
              for (const auto& r : rs) m = std::max(m, std::abs(r.theta_at[w] - theta_true) / theta_true);
              return 100.0 * m;
            });
      t.add(fmt::format("runs within 5% at {} [%]", at_names[w]), res,
            [w, theta_true](const std::vector<RunResult>& rs) {
              double n = 0;
              for (const auto& r : rs) n += std::abs(r.theta_at[w] - theta_true) <= 0.05 * theta_true ? 1.0 : 0.0;
              return 100.0 * n / static_cast<double>(rs.size());
            });
      t.add(fmt::format("sigma_theta at {} RMS [%]", at_names[w]), res,
            [w, theta_true](const std::vector<RunResult>& rs) {
              return 100.0 * rms_of(rs, [w, theta_true](const RunResult& r) { return r.sigma_at[w] / theta_true; });
            });
    }
    t.add("NEES combined (27 expected)", res,
          [](const std::vector<RunResult>& rs) { return pooled(rs, &RunResult::nees, &RunResult::nees_n); });
    if (!json) {
      std::printf(
          "paper scenario, theta_true %.3g deg/s^2/sqrt(Hz), %d seeds, %.0f s at 100 Hz; bank of %zu over "
          "[0, 3e-3] uniform\n",
          theta_true_deg, seeds, duration, bank_size);
    }
    t.print(json, "paper", json_out);
  }

  if (!skip_step) {
    // theta_true steps from 3e-4 to 1.5e-3 halfway (a temperature step changes MEMS drift).
    const StepSpec step{0.5 * duration, 3e-4 * kThetaUnit, 1.5e-3 * kThetaUnit};
    std::vector<Variant> sv = {{"no-forget", bank(BankLinearisation::kCombined, 0.0)},
                               {"forget-300s", bank(BankLinearisation::kCombined, 300.0)},
                               {"forget-900s", bank(BankLinearisation::kCombined, 900.0)}};
    std::vector<std::vector<RunResult>> sres(sv.size(), std::vector<RunResult>(step_seeds));
    bench::for_each_seed(step_seeds, threads, "bank step", [&](int seed) {
      sim::SimOptions so;
      so.seed = static_cast<std::uint64_t>(seed) + 101;
      so.duration = duration;
      so.theta = step.theta_before;
      so.theta_step_time = step.time;
      so.theta_after_step = step.theta_after;
      const bench::SimulatedRun d = bench::simulate(so);
      for (std::size_t v = 0; v < sv.size(); ++v) sres[v][seed] = run(d, sv[v].options, step);
    });
    Table st;
    for (const auto& v : sv) st.columns.push_back(v.name);
    st.add("theta^ at 1000s mean [1e-4]", sres, [](const std::vector<RunResult>& rs) { return mean_theta_1e4(rs, 0); });
    st.add("theta^ at end mean [1e-4]", sres, [](const std::vector<RunResult>& rs) { return mean_theta_1e4(rs, 1); });
    st.add("theta^ at end RMS rel err [%]", sres, [&step](const std::vector<RunResult>& rs) {
      return 100.0 *
             rms_of(rs, [&step](const RunResult& r) { return (r.theta_at[1] - step.theta_after) / step.theta_after; });
    });
    st.add("90% rise time mean [s] (- = never)", sres, [](const std::vector<RunResult>& rs) {
      double s = 0;
      for (const auto& r : rs) s += r.follow_time;  // NaN when a run never followed
      return s / static_cast<double>(rs.size());
    });
    st.add("90% rise time max [s]", sres, [](const std::vector<RunResult>& rs) {
      double m = 0;
      for (const auto& r : rs) {
        if (!std::isfinite(r.follow_time)) return std::nan("");  // a run that never followed
        m = std::max(m, r.follow_time);
      }
      return m;
    });
    st.add("biases RMS from step+300s [deg/h]", sres, [](const std::vector<RunResult>& rs) {
      return std::sqrt(pooled(rs, &RunResult::bias_sq_after, &RunResult::bias_after_n)) / kDph;
    });
    if (!json) {
      std::printf(
          "\ntheta step 3e-4 -> 1.5e-3 at %.0f s, %d seeds; rise time: from the step until theta^ first covers "
          "90 %% of it\n",
          step.time, step_seeds);
    }
    st.print(json, "theta_step", json_out);
  }
  if (json) std::printf("{%s}\n", json_out.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return twinspin::guarded_main("bench_bank", run_main, argc, argv); }
