// bench/accuracy: the paper scenario (MODEL.md §10) on the simulator against truth, for
// the dual-IMU system in its variants and the single-IMU baseline. Prints a table (and
// --json): RMS bias errors for t >= 100 s, rotation-axis scale errors and delta against
// their reported sigma, attitude errors after the run, Monte Carlo NEES still and moving.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <Eigen/Cholesky>
#include <fmt/format.h>

#include "bench/support/scored_run.h"
#include "bench/support/simulated_runs.h"
#include "common/guarded_main.h"
#include "fusion/single_imu_baseline.h"
#include "fusion/twin_estimator.h"
#include "fusion/units.h"
#include "sensors/truth_state.h"
#include "tests/support/consistency.h"

namespace twinspin {
namespace {

using namespace state;

struct Variant {
  std::string name;
  bool baseline = false;
  DeltaColumn delta = DeltaColumn::kCorrected;
  double smoothing = EstimatorOptions{}.smoothing_half_window;  // s
  RateSource rate = RateSource::kBothImus;
  bool align_accelerometers = EstimatorOptions{}.align_accelerometers;
};

// Per run (one seed, one variant).
struct RunResult : bench::Score {                 // Score: the bias errors at the output time, the attitude at the end
  double bias_sq_lagged[6] = {};                  // bias_sq at the filter's own time (lag() samples earlier)
  double scale_err[2] = {}, scale_sigma[2] = {};  // ca_22, cb_11 at the end
  double delta_err = 0, delta_sigma = 0;
  double nees_still = 0, nees_moving = 0;
  std::size_t nees_still_n = 0, nees_moving_n = 0;
  std::size_t steps = 0;
};

double angle_err(double a, double b) { return wrap_pi(a - b); }

using Data = bench::SimulatedRun;
using bench::simulate;

RunResult run_dual(const Data& d, const Variant& v, double still_end) {
  EstimatorOptions o;
  o.filter.rig_errors = false;  // the thesis' 27-state filter, which its numbers are for
  o.filter.delta_column = v.delta;
  o.smoothing_half_window = v.smoothing;
  o.filter.rate_source = v.rate;
  o.align_accelerometers = v.align_accelerometers;
  TwinEstimator est(o);
  RunResult r;
  Estimate e;
  static_cast<bench::Score&>(r) = bench::run_and_score(est, d, e, [&](std::size_t k, const Estimate& ek) {
    if (d.truth[k].t >= bench::kScoreFrom_s) bench::add_bias_errors(ek, d.truth[k - est.lag()], r.bias_sq_lagged);
    // NEES of the filter's own state at its own (lagged) time.
    if (est.stats().filter_steps > 0 && k >= est.lag() && k % 10 == 0) {
      const TruthRow& tc = d.truth[k - est.lag()];
      const double nees = testing::nees_model(est, tc, d.constants);
      if (tc.t < still_end) {
        r.nees_still += nees;
        ++r.nees_still_n;
      } else {
        r.nees_moving += nees;
        ++r.nees_moving_n;
      }
    }
  });
  const FilterMat& P = est.bank().covariance();
  const FilterVec& x = est.bank().x();
  r.scale_err[0] = x(c_index(kCA, 1, 1)) - d.constants.C_a(1, 1);
  r.scale_sigma[0] = std::sqrt(P(c_index(kCA, 1, 1), c_index(kCA, 1, 1)));
  r.scale_err[1] = x(c_index(kCB, 0, 0)) - d.constants.C_b(0, 0);
  r.scale_sigma[1] = std::sqrt(P(c_index(kCB, 0, 0), c_index(kCB, 0, 0)));
  r.delta_err = x(kDelta) - d.constants.delta;
  r.delta_sigma = std::sqrt(P(kDelta, kDelta));
  r.steps = d.samples.size();
  return r;
}

RunResult run_baseline(const Data& d, double still_end) {
  // IMU A with its table stopped at 0 (the simulation for the baseline runs so): body-fixed.
  SingleImuBaseline b(AttitudeOptions{}, 59.94 * kDeg, 0.0, 0.0, still_end);
  double t_prev = 0.0;
  for (const SyncedSample& s : d.samples) {
    b.step(s.gyro_a, s.acc_a, s.t - t_prev);
    t_prev = s.t;
  }
  RunResult r;
  const TruthRow& tr = d.truth.back();
  const Euler e = b.euler();
  r.att_err[0] = angle_err(e.heading, tr.euler.heading);
  r.att_err[1] = angle_err(e.pitch, tr.euler.pitch);
  r.att_err[2] = angle_err(e.roll, tr.euler.roll);
  r.steps = d.samples.size();
  return r;
}

}  // namespace
}  // namespace twinspin

namespace {

int run(int argc, char** argv) {
  using namespace twinspin;
  CLI::App app{
      "Accuracy of the dual-IMU system on the paper scenario (MODEL.md §10) against the simulator's truth.\n"
      "Prints a table of errors (bias °/h, scale ppm, delta arcmin, attitude °) and NEES; --json for programs."};
  int seeds = 10, threads = 2;
  double duration = 3600.0, rate = 100.0;
  bool json = false;
  std::vector<std::string> only;
  app.add_option("--seeds", seeds, "Monte Carlo runs (seeds 1..N), default 10")->check(CLI::PositiveNumber);
  app.add_option("--duration", duration, "run length, s (default 3600)")->check(CLI::Range(700.0, 36000.0));
  app.add_option("--rate", rate, "sample rate, Hz (default 100)")->check(CLI::Range(100.0, 1000.0));
  app.add_option("--threads", threads, "worker threads (default 2)")->check(CLI::Range(1, 64));
  app.add_option("--only", only, "run only these variants (names as in the table header)");
  app.add_flag("--json", json, "print the results as one JSON object");
  CLI11_PARSE(app, argc, argv);

  const double still_end = 600.0;
  const double kDefaultSmoothing = EstimatorOptions{}.smoothing_half_window;
  std::vector<Variant> variants = {
      {"corrected+smooth", false, DeltaColumn::kCorrected, kDefaultSmoothing, RateSource::kBothImus},
      {"thesis-rate", false, DeltaColumn::kCorrected, kDefaultSmoothing, RateSource::kThesisImuB},
      {"literal-delta", false, DeltaColumn::kLiteral, kDefaultSmoothing, RateSource::kBothImus},
      {"raw-F", false, DeltaColumn::kCorrected, 0.0, RateSource::kBothImus},
      {"accel-align", false, DeltaColumn::kCorrected, kDefaultSmoothing, RateSource::kBothImus, true},
      {"single-IMU", true},
  };
  if (!only.empty()) {
    std::erase_if(variants,
                  [&](const Variant& v) { return std::find(only.begin(), only.end(), v.name) == only.end(); });
  }

  std::vector<std::vector<RunResult>> results(variants.size(), std::vector<RunResult>(seeds));
  bench::for_each_seed(seeds, threads, "accuracy", [&](int seed) {
    sim::SimOptions so;
    so.seed = static_cast<std::uint64_t>(seed) + 1;
    so.duration = duration;
    so.rate_hz = rate;
    const Data d = simulate(so);
    for (std::size_t v = 0; v < variants.size(); ++v) {
      if (variants[v].baseline) {
        sim::SimOptions sb = so;
        sb.table_a.kind = motor::ModulationLaw::Kind::kStopped;
        sb.table_b.kind = motor::ModulationLaw::Kind::kStopped;
        results[v][seed] = run_baseline(simulate(sb), still_end);
      } else {
        results[v][seed] = run_dual(d, variants[v], still_end);
      }
    }
  });

  // Aggregate over seeds.
  struct Row {
    std::string name;
    std::vector<double> values;
  };
  std::vector<Row> rows;
  auto add = [&](const std::string& name, auto f) {
    Row r{name, {}};
    r.values.reserve(variants.size());
    for (std::size_t v = 0; v < variants.size(); ++v) r.values.push_back(f(variants[v], results[v]));
    rows.push_back(r);
  };
  const char* bias_names[6] = {"eps_a_x", "eps_a_y", "eps_a_z", "eps_b_x", "eps_b_y", "eps_b_z"};
  const double nan = std::nan("");
  // Bias RMS over t >= 100 s: against the truth at the output time (what a user gets
  // now) and at the filter's own time, 0.25 s earlier (the bias random walk in between
  // adds theta sqrt(0.25 s) = 1.1 deg/h in quadrature).
  auto bias_rms = [nan](double(RunResult::*sums)[6], int i) {
    return [=](const Variant& v, const std::vector<RunResult>& rs) {
      if (v.baseline) return nan;
      return bench::bias_rms(rs, i, 1, sums) / kDph;
    };
  };
  for (int i = 0; i < 6; ++i)
    add(fmt::format("{} RMS t>=100s [deg/h]", bias_names[i]), bias_rms(&RunResult::bias_sq, i));
  for (int i = 0; i < 6; ++i)
    add(fmt::format("{} RMS at filter time [deg/h]", bias_names[i]), bias_rms(&RunResult::bias_sq_lagged, i));
  auto rms_over_seeds = [&](auto get) {
    return [get, nan](const Variant& v, const std::vector<RunResult>& rs) {
      if (v.baseline) return nan;
      double s = 0;
      for (const auto& r : rs) s += std::pow(get(r), 2);
      return std::sqrt(s / static_cast<double>(rs.size()));
    };
  };
  add("ca_22 final err RMS [ppm]", rms_over_seeds([](const RunResult& r) { return r.scale_err[0] * 1e6; }));
  add("ca_22 final sigma RMS [ppm]", rms_over_seeds([](const RunResult& r) { return r.scale_sigma[0] * 1e6; }));
  add("cb_11 final err RMS [ppm]", rms_over_seeds([](const RunResult& r) { return r.scale_err[1] * 1e6; }));
  add("cb_11 final sigma RMS [ppm]", rms_over_seeds([](const RunResult& r) { return r.scale_sigma[1] * 1e6; }));
  add("delta final err RMS [arcmin]", rms_over_seeds([](const RunResult& r) { return r.delta_err / kDeg * 60; }));
  add("delta final sigma RMS [arcmin]", rms_over_seeds([](const RunResult& r) { return r.delta_sigma / kDeg * 60; }));
  const char* att_names[3] = {"heading", "pitch", "roll"};
  for (int i = 0; i < 3; ++i) {
    add(fmt::format("{} err at end RMS [deg]", att_names[i]), [&](const Variant&, const std::vector<RunResult>& rs) {
      double s = 0;
      for (const auto& r : rs) s += std::pow(r.att_err[i] / kDeg, 2);
      return std::sqrt(s / static_cast<double>(rs.size()));
    });
    add(fmt::format("{} err at end max [deg]", att_names[i]), [&](const Variant&, const std::vector<RunResult>& rs) {
      double m = 0;
      for (const auto& r : rs) m = std::max(m, std::abs(r.att_err[i] / kDeg));
      return m;
    });
  }
  // Mean of a per-run sum over the pooled per-run counts (NEES over all runs and times).
  auto pooled_mean = [nan](double RunResult::*sum, std::size_t RunResult::*count) {
    return [=](const Variant& v, const std::vector<RunResult>& rs) {
      if (v.baseline) return nan;
      double s = 0;
      std::size_t n = 0;
      for (const auto& r : rs) {
        s += r.*sum;
        n += r.*count;
      }
      return s / static_cast<double>(n);
    };
  };
  add("NEES still (27 expected)", pooled_mean(&RunResult::nees_still, &RunResult::nees_still_n));
  add("NEES moving (27 expected)", pooled_mean(&RunResult::nees_moving, &RunResult::nees_moving_n));

  if (json) {
    std::string out =
        fmt::format(R"({{"seeds": {}, "duration_s": {}, "rate_hz": {}, "variants": {{)", seeds, duration, rate);
    for (std::size_t v = 0; v < variants.size(); ++v) {
      out += fmt::format("{}\"{}\": {{", v != 0 ? ", " : "", variants[v].name);
      for (std::size_t i = 0; i < rows.size(); ++i) {
        const double x = rows[i].values[v];
        out += fmt::format("{}\"{}\": {}", i != 0 ? ", " : "", rows[i].name,
                           std::isfinite(x) ? fmt::format("{:.6g}", x) : "null");
      }
      out += "}";
    }
    std::printf("%s}}\n", out.c_str());
    return 0;
  }
  std::printf(
      "paper scenario, %d seeds, %.0f s at %.0f Hz; NEES 95%% band for the mean over runs and time is wide "
      "(time samples correlate): see tests for the chi-square check\n",
      seeds, duration, rate);
  std::printf("%-32s", "metric");
  for (const auto& v : variants) std::printf(" %16s", v.name.c_str());
  std::printf("\n");
  for (const auto& r : rows) {
    std::printf("%-32s", r.name.c_str());
    for (double x : r.values) std::printf(" %16s", std::isfinite(x) ? fmt::format("{:.4g}", x).c_str() : "-");
    std::printf("\n");
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return twinspin::guarded_main("bench_accuracy", run, argc, argv); }
