// bench/temperature: gyro bias temperature drift on the paper scenario (MODEL.md §10).
// Both IMUs warm by 20 degC over the hour; every gyro axis has a bias temperature
// coefficient of 0.02 deg/s/degC (72 deg/h/degC) with a random sign per axis (from the
// seed). Why that value: the MPU6050 datasheet gives the zero-rate output's variation
// over -40..85 degC as +-20 deg/s, i.e. up to 0.16 deg/s/degC if it were linear and all
// of one sign — a worst-case bound; measured parts show a few hundredths of a deg/s per
// degC, so 0.02 sits in the middle of the 0.01-0.03 deg/s/degC that is typical. Over a
// 20 degC warm-up it moves each bias by 0.4 deg/s, 40x Table 1's post-alignment sigma.
//
// Three temperature models in the estimator (EstimatorOptions::gyro_temp_coeff_*):
//   none   — the filter's random walk has to follow the drift alone;
//   fitted — the coefficients of a calibration run (TemperatureRegression on the bias
//            estimates from 300 s on, as `twinspin-calibrate temperature` does) of the
//            same device (its misalignments, scale errors, delta, accelerometer biases and
//            temperature coefficients) with another noise seed and another turn-on bias;
//   true   — the simulator's coefficients (the upper bound).
// Each with the single EKF and with the grid bank (MODEL.md §7). Prints a table (and
// --json): the six biases' RMS error for t >= 100 s, eps_A^z's, heading, pitch and roll
// errors at the end, and the RMS error of the fitted coefficients.
#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "bench/support/scored_run.h"
#include "bench/support/simulated_runs.h"
#include "bench/support/table.h"
#include "common/guarded_main.h"
#include "fusion/temperature_calibration.h"
#include "fusion/twin_estimator.h"
#include "fusion/units.h"

namespace twinspin {
namespace {

using namespace state;

constexpr std::uint64_t kCalibrationSeedOffset = 1000;

enum class TempModel { kNone, kFitted, kTrue };

struct Variant {
  std::string name;
  TempModel model = TempModel::kNone;
  std::size_t bank_size = 1;
};

struct RunResult : bench::Score {
  double coeff_err_sq = 0.0;  // fitted - true coefficients, sum over the six axes, (rad/s/degC)^2
};

// The paper scenario with the temperature ramp; the device's temperature coefficients
// have random signs from the seed.
sim::SimOptions warming_run(std::uint64_t seed, double duration, double ramp_c, double coeff) {
  sim::SimOptions so;
  so.seed = seed;
  so.duration = duration;
  so.temperature_rate = ramp_c / duration;
  std::mt19937_64 signs(seed ^ 0x7e3a9c1d5b2f4e61ULL);
  auto draw = [&] {
    Vec3 k;
    for (int i = 0; i < 3; ++i) k(i) = (signs() & 1U) != 0U ? coeff : -coeff;
    return k;
  };
  so.gyro_temp_coeff_a = draw();
  so.gyro_temp_coeff_b = draw();
  return so;
}

// The calibration run of the same device: its constant errors and temperature
// coefficients, another noise seed and the turn-on gyro biases of that seed.
sim::SimOptions calibration_run(const sim::SimOptions& device_options) {
  const sim::RigSimulator device(device_options);
  sim::SimOptions so = device_options;
  so.seed = device_options.seed + kCalibrationSeedOffset;
  const sim::RigSimulator other(so);
  so.imu_a_errors = device.imu_a_errors();
  so.imu_b_errors = device.imu_b_errors();
  so.imu_a_errors->gyro_bias0 = other.imu_a_errors().gyro_bias0;
  so.imu_b_errors->gyro_bias0 = other.imu_b_errors().gyro_bias0;
  so.delta = device.constants().delta;
  return so;
}

struct Coefficients {
  Vec3 a = Vec3::Zero(), b = Vec3::Zero();  // rad/s/degC
};

// twinspin-calibrate temperature on a run: the bias estimates (no temperature model)
// regressed on the IMU temperatures from from_s on (temperature_calibration.h).
Coefficients calibrate(const bench::SimulatedRun& d, const EstimatorOptions& options, double from_s) {
  TwinEstimator est(options);
  TemperatureRegression reg_a(options.temp_ref), reg_b(options.temp_ref);
  Estimate e;
  for (const SyncedSample& s : d.samples) {
    if (est.process(s, e) && s.t - d.samples.front().t >= from_s && e.mode != Mode::kAlignment) {
      reg_a.add(s.temp_a, e.x.segment<3>(kEpsA));
      reg_b.add(s.temp_b, e.x.segment<3>(kEpsB));
    }
  }
  const TemperatureFit fa = reg_a.solve(), fb = reg_b.solve();
  Coefficients c;
  if (fa.ok) c.a = fa.k;
  if (fb.ok) c.b = fb.k;
  return c;
}

RunResult run(const bench::SimulatedRun& d, const EstimatorOptions& o) {
  TwinEstimator est(o);
  RunResult r;
  Estimate e;
  static_cast<bench::Score&>(r) = bench::run_and_score(est, d, e, [](std::size_t, const Estimate&) {});
  return r;
}

double bias_rms(const std::vector<RunResult>& rs, int first, int count) {
  return bench::bias_rms(rs, first, count) / kDph;
}

}  // namespace
}  // namespace twinspin

namespace {

int run_main(int argc, char** argv) {
  using namespace twinspin;
  CLI::App app{
      "Gyro bias temperature drift on the paper scenario (MODEL.md §10): no temperature model, coefficients\n"
      "fitted on a calibration run of the same device, the true coefficients; single EKF and grid bank.\n"
      "Prints a table (biases deg/h, attitude deg, coefficients deg/h/degC); --json for programs. Exit\n"
      "codes: 0 done, 2 bad arguments."};
  int seeds = 10, threads = 2;
  std::size_t bank_size = 16;
  double duration = 3600.0, ramp_c = 20.0, coeff_dph = 72.0, from_s = 300.0;
  bool json = false;
  app.add_option("--seeds", seeds, "Monte Carlo runs (seeds 1..N), default 10")->check(CLI::PositiveNumber);
  app.add_option("--bank", bank_size, "filters in the bank M (0 = single EKF only), default 16")
      ->check(CLI::Range(0, 32));
  app.add_option("--duration", duration, "run length, s (default 3600)")->check(CLI::Range(900.0, 36000.0));
  app.add_option("--ramp", ramp_c, "temperature rise over the run, degC (default 20)")->check(CLI::Range(0.0, 100.0));
  app.add_option("--coeff", coeff_dph,
                 "gyro bias temperature coefficient, deg/h/degC, random sign per axis (default 72)")
      ->check(CLI::Range(0.0, 600.0));
  app.add_option("--from", from_s, "calibration: bias estimates from this time on, s (default 300)")
      ->check(CLI::Range(0.0, 3600.0));
  app.add_option("--threads", threads, "worker threads (default 2)")->check(CLI::Range(1, 64));
  app.add_flag("--json", json, "print the results as one JSON object");
  CLI11_PARSE(app, argc, argv);

  std::vector<Variant> variants = {
      {"ekf-none", TempModel::kNone, 1}, {"ekf-fitted", TempModel::kFitted, 1}, {"ekf-true", TempModel::kTrue, 1}};
  if (bank_size >= 2) {
    for (TempModel m : {TempModel::kNone, TempModel::kFitted, TempModel::kTrue}) {
      const char* names[3] = {"none", "fitted", "true"};
      variants.push_back({fmt::format("bank-{}", names[static_cast<int>(m)]), m, bank_size});
    }
  }
  const double coeff = coeff_dph * kDph;  // rad/s/degC
  std::vector<std::vector<RunResult>> res(variants.size(), std::vector<RunResult>(static_cast<std::size_t>(seeds)));
  bench::for_each_seed(seeds, threads, "temperature", [&](int seed) {
    const sim::SimOptions so = warming_run(static_cast<std::uint64_t>(seed) + 1, duration, ramp_c, coeff);
    const EstimatorOptions plain;
    const Coefficients fitted = calibrate(bench::simulate(calibration_run(so)), plain, from_s);
    const bench::SimulatedRun d = bench::simulate(so);
    for (std::size_t v = 0; v < variants.size(); ++v) {
      EstimatorOptions o = plain;
      o.bank.size = variants[v].bank_size;
      o.temp_ref = so.temperature;
      if (variants[v].model == TempModel::kFitted) {
        o.gyro_temp_coeff_a = fitted.a;
        o.gyro_temp_coeff_b = fitted.b;
      } else if (variants[v].model == TempModel::kTrue) {
        o.gyro_temp_coeff_a = so.gyro_temp_coeff_a;
        o.gyro_temp_coeff_b = so.gyro_temp_coeff_b;
      }
      RunResult& r = res[v][static_cast<std::size_t>(seed)];
      r = run(d, o);
      r.coeff_err_sq = (o.gyro_temp_coeff_a - so.gyro_temp_coeff_a).squaredNorm() +
                       (o.gyro_temp_coeff_b - so.gyro_temp_coeff_b).squaredNorm();
    }
  });

  bench::Table t;
  for (const auto& v : variants) t.columns.push_back(v.name);
  t.add("all six biases RMS t>=100s [deg/h]", res, [](const std::vector<RunResult>& rs) { return bias_rms(rs, 0, 6); });
  t.add("eps_a_z RMS t>=100s [deg/h]", res, [](const std::vector<RunResult>& rs) { return bias_rms(rs, 2, 1); });
  const char* att_names[3] = {"heading", "pitch", "roll"};
  for (int i = 0; i < 3; ++i) {
    t.add(fmt::format("{} err at end RMS [deg]", att_names[i]), res, [i](const std::vector<RunResult>& rs) {
      return bench::rms_of(rs, [i](const RunResult& r) { return r.att_err[i] / kDeg; });
    });
  }
  t.add("temp coeff err RMS [deg/h/degC]", res, [](const std::vector<RunResult>& rs) {
    return bench::rms_of(rs, [](const RunResult& r) { return std::sqrt(r.coeff_err_sq / 6.0) / kDph; });
  });
  if (!json) {
    std::printf(
        "paper scenario, %d seeds, %.0f s at 100 Hz; temperature +%.0f degC over the run, gyro bias temperature "
        "coefficient %.0f deg/h/degC (random sign per axis); fitted: calibration run of the same device, noise "
        "seed +%llu, estimates from %.0f s\n",
        seeds, duration, ramp_c, coeff_dph, static_cast<unsigned long long>(kCalibrationSeedOffset), from_s);
  }
  bench::print_only_table(t, json, "temperature");
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return twinspin::guarded_main("bench_temperature", run_main, argc, argv); }
