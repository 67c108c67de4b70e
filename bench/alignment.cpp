// bench/alignment: the alignment mode (MODEL.md §8) on the simulator: a still vehicle
// (pitch and roll drawn per seed, uniform in +-5 deg), Table 1 sensor errors, table B's
// assembly angle delta drawn from its prior (sigma 1 deg). With both tables turning, the
// accelerometer alignment (fusion/accel_bias_alignment.h) fits f_b and both IMUs' biases;
// it is given delta^ = 0 (the filter's estimate while levelling) and the prior sigma
// 1 deg, as the estimator has them. Against it: the mean-specific-force levelling with
// the tables stopped (biases not estimated; sigma: the estimator's level_tilt_sigma and
// Table 1's bias sigma), the fit with delta held at 0 (the fit before delta was an
// unknown) and with delta known (the bound once the filter has learnt delta). Prints a
// table (and --json): pitch and roll errors and reported sigmas, accelerometer bias
// errors per IMU and sigmas, and the RMS of error / sigma (1 = consistent).
// A second table: the estimator's alignment (TwinEstimator, the given heading off by
// N(0, 1 deg)) at its end — by itself after the 10 s levelling, or on command after 300 s
// (alignment.finish: command) — with and without the Earth-rate update while still, and
// the 10 s alignment 290 s later (Earth rate in the autonomous mode): heading, pitch, roll
// and the vertical gyro biases, errors and sigmas (err/sigma: the RMS over the seeds of
// each seed's ratio; 95 % band of a consistent filter sqrt(chi2(N)/N), N seeds: 0.92-1.08
// for N = 300). Against the shipped 46 states: the thesis' 27 (rig_errors off), and the 46
// with the truth's G and tau drawn from their prior.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "bench/support/simulated_runs.h"
#include "bench/support/table.h"
#include "common/guarded_main.h"
#include "fusion/accel_bias_alignment.h"
#include "fusion/attitude.h"
#include "fusion/twin_estimator.h"
#include "sensors/sim/rig_simulator.h"

namespace twinspin {
namespace {

// One alignment result against the truth.
struct Result {
  double err[2] = {}, sigma[2] = {};                  // pitch, roll, rad
  Vec3 bias_err[2] = {Vec3::Zero(), Vec3::Zero()};    // IMU A, B, m/s^2
  Vec3 bias_sigma[2] = {Vec3::Zero(), Vec3::Zero()};  // m/s^2
};

struct Variant {
  std::string name;
  bool tables_turning = true;
  double duration = 300.0;  // s of still data used
  enum class Delta { kPrior, kHeldAtZero, kKnown } delta = Delta::kPrior;
};

Result evaluate(const AccelAlignment& fit, const TruthRow& truth, const TruthConstants& c) {
  Result r;
  r.err[0] = wrap_pi(fit.attitude.pitch - truth.euler.pitch);
  r.err[1] = wrap_pi(fit.attitude.roll - truth.euler.roll);
  r.sigma[0] = fit.sigma.pitch;
  r.sigma[1] = fit.sigma.roll;
  r.bias_err[0] = fit.bias_a - c.acc_bias_a;
  r.bias_err[1] = fit.bias_b - c.acc_bias_b;
  r.bias_sigma[0] = fit.P.diagonal().segment<3>(AccelAlignment::kBiasA).cwiseSqrt();
  r.bias_sigma[1] = fit.P.diagonal().segment<3>(AccelAlignment::kBiasB).cwiseSqrt();
  return r;
}

sim::SimOptions still_run(int seed, double duration, bool tables_turning) {
  sim::SimOptions so;
  so.seed = static_cast<std::uint64_t>(seed) + 1;
  so.duration = duration;
  so.profile.kind = sim::ProfileKind::kStill;
  sim::NormalStream attitude(so.seed, sim::NoiseSource::kProfile);  // unused by the still profile
  so.profile.initial = Euler{2.0 * std::numbers::pi * attitude.uniform(), (10.0 * attitude.uniform() - 5.0) * kDeg,
                             (10.0 * attitude.uniform() - 5.0) * kDeg};
  if (!tables_turning) {
    so.table_a.kind = motor::ModulationLaw::Kind::kStopped;
    so.table_b.kind = motor::ModulationLaw::Kind::kStopped;
  }
  return so;
}

// Tables turning: the fit at every variant's duration, with its delta treatment.
void run_turning(int seed, double duration, const std::vector<Variant>& variants, std::vector<Result*>& out) {
  const sim::SimOptions so = still_run(seed, duration, true);
  sim::RigSimulator rig(so);
  const double accel_sigma = so.accel_noise_a.x() * std::sqrt(so.rate_hz / so.noise_reference_rate_hz);
  AccelBiasAlignment al(accel_sigma, EstimatorOptions{}.filter.sigma_delta0);
  SyncedSample s;
  TruthRow t;
  double enc_prev[2] = {0.0, 0.0};
  bool have_prev = false;
  while (rig.next(s, t)) {
    // Interval-mean accelerometers against the encoder angles at the interval's middle
    // (the mean of the readings at its ends), as the estimator does.
    if (have_prev) al.add(0.5 * (enc_prev[0] + s.enc_a), 0.5 * (enc_prev[1] + s.enc_b), 0.0, s.acc_a, s.acc_b);
    enc_prev[0] = s.enc_a;
    enc_prev[1] = s.enc_b;
    have_prev = true;
    for (std::size_t v = 0; v < variants.size(); ++v) {
      const Variant& var = variants[v];
      if (!var.tables_turning || std::abs(t.t - var.duration) > 0.5 / so.rate_hz) continue;
      const double delta_true = rig.constants().delta, heading = t.euler.heading;
      const double delta_sigma = EstimatorOptions{}.filter.sigma_delta0;
      const AccelAlignment fit = var.delta == Variant::Delta::kPrior   ? al.solve(heading, 0.0, delta_sigma)
                                 : var.delta == Variant::Delta::kKnown ? al.solve(heading, delta_true, 0.0)
                                                                       : al.solve(heading, 0.0, 0.0);
      *out[v] = evaluate(fit, t, rig.constants());
    }
  }
}

// Tables stopped: pitch and roll from the mean specific force of both IMUs (the
// estimator's levelling without the fit), biases not estimated.
void run_stopped(int seed, double duration, const std::vector<Variant>& variants, std::vector<Result*>& out) {
  const sim::SimOptions so = still_run(seed, duration, false);
  sim::RigSimulator rig(so);
  SyncedSample s;
  TruthRow t;
  Vec3 sum = Vec3::Zero();
  std::size_t n = 0;
  while (rig.next(s, t)) {
    // MODEL.md §4 with the tables at their (stopped) encoder angles: f_b = C_pK_b f_K.
    sum += 0.5 * (C_b_pA(s.enc_a).transpose() * s.acc_a + C_b_pB(s.enc_b, 0.0).transpose() * s.acc_b);
    ++n;
    for (std::size_t v = 0; v < variants.size(); ++v) {
      const Variant& var = variants[v];
      if (var.tables_turning || std::abs(t.t - var.duration) > 0.5 / so.rate_hz) continue;
      AccelAlignment level;
      level.attitude = level_from_accelerometers(sum / static_cast<double>(n), t.euler.heading);
      const double tilt_sigma = EstimatorOptions{}.level_tilt_sigma, bias_sigma = sim::ImuErrorSigmas{}.accel_bias;
      level.sigma = Euler{0.0, tilt_sigma, tilt_sigma};
      level.P.diagonal().segment<6>(AccelAlignment::kBiasA).setConstant(bias_sigma * bias_sigma);
      *out[v] = evaluate(level, t, rig.constants());
    }
  }
}

// The estimator's alignment: its end by itself or on command at finish_t, the estimate
// reported at the end or at report_t.
struct EstimatorVariant {
  std::string name;
  bool on_command = false;
  bool earth_rate = true;
  double finish_t = 0.0;   // s, the command (on_command)
  double report_t = 0.0;   // s; 0 = the first estimate after the end
  bool rig_errors = true;  // the filter's real-rig states (filter.rig_errors); false: the thesis' 27
  // The truth's G_A, G_B and tau drawn from the filter's prior (MODEL.md §11), so that the
  // err/sigma rows test a Monte Carlo whose truth is a draw of what the filter assumes
  // (with the default G = 0, tau = 0 the states' prior explains errors that are not there).
  bool draw_rig_errors = false;
};

struct EstimatorResult {
  double err[3] = {}, sigma[3] = {};          // heading, pitch, roll, rad
  double eps_err[2] = {}, eps_sigma[2] = {};  // eps_A_z, eps_B_z, rad/s
  double end_t = 0.0;                         // s, the estimate's time
};

EstimatorResult run_estimator(int seed, const EstimatorVariant& v) {
  const double until = std::max({v.finish_t, v.report_t, EstimatorOptions{}.level_duration}) + 1.0;
  EstimatorOptions o;
  o.alignment.finish_automatically = !v.on_command;
  o.earth_rate.enabled = v.earth_rate;
  o.filter.rig_errors = v.rig_errors;
  sim::SimOptions so = still_run(seed, until, true);
  if (v.draw_rig_errors) {
    so.gyro_g_sensitivity_sigma = o.filter.sigma_g_sensitivity0;
    sim::NormalStream tau(static_cast<std::uint64_t>(seed) + 1, sim::NoiseSource::kGSensitivity);
    so.time_offset_b = o.filter.sigma_time_offset0 * tau.normal();
  }
  sim::RigSimulator rig(so);
  sim::NormalStream heading_error(static_cast<std::uint64_t>(seed) + 1, sim::NoiseSource::kGnss);
  TwinEstimator est(o);
  SyncedSample s;
  TruthRow t;
  Estimate e;
  EstimatorResult r;
  bool first = true;
  while (rig.next(s, t)) {
    if (first) {
      est.set_heading(t.euler.heading + o.initial_heading_sigma * heading_error.normal(), o.initial_heading_sigma);
      first = false;
    }
    est.process(s, e);
    const bool report = v.report_t > 0.0 ? s.t >= v.report_t : e.mode != Mode::kAlignment;
    if (report) {
      const double truth[3] = {t.euler.heading, t.euler.pitch, t.euler.roll};
      const double est_angle[3] = {e.euler.heading, e.euler.pitch, e.euler.roll};
      const double sig[3] = {e.sigma_euler.heading, e.sigma_euler.pitch, e.sigma_euler.roll};
      for (int i = 0; i < 3; ++i) {
        r.err[i] = wrap_pi(est_angle[i] - truth[i]);
        r.sigma[i] = sig[i];
      }
      r.eps_err[0] = e.x(state::kEpsA + 2) - t.bias_a.z();
      r.eps_err[1] = e.x(state::kEpsB + 2) - t.bias_b.z();
      r.eps_sigma[0] = e.sigma(state::kEpsA + 2);
      r.eps_sigma[1] = e.sigma(state::kEpsB + 2);
      r.end_t = s.t;
      break;
    }
    if (v.on_command && s.t >= v.finish_t && est.alignment().aligning) est.finish_alignment();
  }
  return r;
}

double pooled_rms(const std::vector<Result>& rs, Vec3 const (Result::*field)[2], int imu) {
  double s = 0.0;
  for (const auto& r : rs) s += (r.*field)[imu].squaredNorm();
  return std::sqrt(s / (3.0 * static_cast<double>(rs.size())));
}

double pooled_normalised_rms(const std::vector<Result>& rs, int imu) {
  double s = 0.0;
  for (const auto& r : rs) s += r.bias_err[imu].cwiseQuotient(r.bias_sigma[imu]).squaredNorm();
  return std::sqrt(s / (3.0 * static_cast<double>(rs.size())));
}

}  // namespace
}  // namespace twinspin

namespace {

int run_main(int argc, char** argv) {
  using namespace twinspin;
  CLI::App app{
      "The alignment mode (MODEL.md §8) on a still vehicle: the accelerometer alignment with both tables\n"
      "turning (delta unknown, prior 1 deg) against the levelling with the tables stopped. Prints a table\n"
      "(angles deg, biases mm/s^2, err/sigma 1 = consistent); --json for programs. Exit codes: 0 done, 2 bad\n"
      "arguments."};
  int seeds = 10, threads = 2;
  bool json = false;
  app.add_option("--seeds", seeds, "Monte Carlo runs (seeds 1..N), default 10")->check(CLI::PositiveNumber);
  app.add_option("--threads", threads, "worker threads (default 2)")->check(CLI::Range(1, 64));
  app.add_flag("--json", json, "print the results as one JSON object");
  bool end_only = false;
  app.add_flag("--end-only", end_only,
               "only the estimator's alignments that end by themselves after the levelling (10 s each: many seeds "
               "quickly); no accelerometer-fit table");
  CLI11_PARSE(app, argc, argv);

  using D = Variant::Delta;
  const std::vector<Variant> variants = {
      {"stopped-100s", false, 100.0, D::kPrior},     {"stopped-300s", false, 300.0, D::kPrior},
      {"fit-100s", true, 100.0, D::kPrior},          {"fit-300s", true, 300.0, D::kPrior},
      {"fit-300s-d=0", true, 300.0, D::kHeldAtZero}, {"fit-300s-d-known", true, 300.0, D::kKnown},
  };
  std::vector<std::vector<Result>> res(variants.size(), std::vector<Result>(static_cast<std::size_t>(seeds)));
  if (!end_only)
    bench::for_each_seed(seeds, threads, "alignment", [&](int seed) {
      std::vector<Result*> out;
      out.reserve(variants.size());
      for (auto& r : res) out.push_back(&r[static_cast<std::size_t>(seed)]);
      run_turning(seed, 300.0, variants, out);
      run_stopped(seed, 300.0, variants, out);
    });

  std::vector<EstimatorVariant> est_variants = {
      {"auto-end", false, true, 0.0, 0.0},           {"auto-end-noER", false, false, 0.0, 0.0},
      {"auto-at-300s", false, true, 0.0, 300.0},     {"cmd-300s-end", true, true, 300.0, 0.0},
      {"cmd-300s-noER", true, false, 300.0, 0.0},    {"auto-end-rigdraw", false, true, 0.0, 0.0, true, true},
      {"auto-end-27", false, true, 0.0, 0.0, false}, {"auto-end-27-noER", false, false, 0.0, 0.0, false},
  };
  if (end_only) std::erase_if(est_variants, [](const EstimatorVariant& v) { return v.on_command || v.report_t > 0.0; });
  std::vector<std::vector<EstimatorResult>> est_res(est_variants.size(),
                                                    std::vector<EstimatorResult>(static_cast<std::size_t>(seeds)));
  bench::for_each_seed(seeds, threads, "alignment (estimator)", [&](int seed) {
    for (std::size_t v = 0; v < est_variants.size(); ++v) {
      est_res[v][static_cast<std::size_t>(seed)] = run_estimator(seed, est_variants[v]);
    }
  });

  bench::Table t;
  for (const auto& v : variants) t.columns.push_back(v.name);
  const char* angle_names[2] = {"pitch", "roll"};
  for (int i = 0; i < 2; ++i) {
    t.add(fmt::format("{} err RMS [deg]", angle_names[i]), res, [i](const std::vector<Result>& rs) {
      return bench::rms_of(rs, [i](const Result& r) { return r.err[i] / kDeg; });
    });
    t.add(fmt::format("{} sigma RMS [deg]", angle_names[i]), res, [i](const std::vector<Result>& rs) {
      return bench::rms_of(rs, [i](const Result& r) { return r.sigma[i] / kDeg; });
    });
    t.add(fmt::format("{} err/sigma RMS", angle_names[i]), res, [i](const std::vector<Result>& rs) {
      return bench::rms_of(rs, [i](const Result& r) { return r.err[i] / r.sigma[i]; });
    });
  }
  const char* imu_names[2] = {"A", "B"};
  for (int k = 0; k < 2; ++k) {
    t.add(fmt::format("accel bias {} err RMS [mm/s^2]", imu_names[k]), res,
          [k](const std::vector<Result>& rs) { return 1e3 * pooled_rms(rs, &Result::bias_err, k); });
    t.add(fmt::format("accel bias {} sigma RMS [mm/s^2]", imu_names[k]), res,
          [k](const std::vector<Result>& rs) { return 1e3 * pooled_rms(rs, &Result::bias_sigma, k); });
    t.add(fmt::format("accel bias {} err/sigma RMS", imu_names[k]), res,
          [k](const std::vector<Result>& rs) { return pooled_normalised_rms(rs, k); });
    // The axis delta reaches (accel_bias_alignment.h): y of A (its table axis), x of B.
    const int axis = k == 0 ? 1 : 0;
    t.add(fmt::format("  {}_{} err RMS [mm/s^2]", imu_names[k], "xyz"[axis]), res,
          [k, axis](const std::vector<Result>& rs) {
            return 1e3 * bench::rms_of(rs, [k, axis](const Result& r) { return r.bias_err[k](axis); });
          });
    t.add(fmt::format("  {}_{} sigma RMS [mm/s^2]", imu_names[k], "xyz"[axis]), res,
          [k, axis](const std::vector<Result>& rs) {
            return 1e3 * bench::rms_of(rs, [k, axis](const Result& r) { return r.bias_sigma[k](axis); });
          });
  }
  if (!json && !end_only) {
    std::printf(
        "still vehicle, pitch and roll uniform in +-5 deg, Table 1 errors, delta ~ N(0, 1 deg), %d seeds, 100 Hz;\n"
        "fit: delta^ = 0 with prior sigma 1 deg; d=0: delta held at 0; d-known: delta given exactly\n",
        seeds);
  }
  bench::Table te;
  for (const auto& v : est_variants) te.columns.push_back(v.name);
  te.add("time of the estimate [s]", est_res, [](const std::vector<EstimatorResult>& rs) {
    return bench::rms_of(rs, [](const EstimatorResult& r) { return r.end_t; });
  });
  const char* est_angles[3] = {"heading", "pitch", "roll"};
  for (int i = 0; i < 3; ++i) {
    te.add(fmt::format("{} err RMS [deg]", est_angles[i]), est_res, [i](const std::vector<EstimatorResult>& rs) {
      return bench::rms_of(rs, [i](const EstimatorResult& r) { return r.err[i] / kDeg; });
    });
    te.add(fmt::format("{} sigma RMS [deg]", est_angles[i]), est_res, [i](const std::vector<EstimatorResult>& rs) {
      return bench::rms_of(rs, [i](const EstimatorResult& r) { return r.sigma[i] / kDeg; });
    });
    te.add(fmt::format("{} err/sigma RMS", est_angles[i]), est_res, [i](const std::vector<EstimatorResult>& rs) {
      return bench::rms_of(rs, [i](const EstimatorResult& r) { return r.err[i] / r.sigma[i]; });
    });
  }
  for (int k = 0; k < 2; ++k) {
    te.add(fmt::format("eps_{}_z err RMS [deg/h]", imu_names[k]), est_res, [k](const std::vector<EstimatorResult>& rs) {
      return bench::rms_of(rs, [k](const EstimatorResult& r) { return r.eps_err[k] / kDeg * 3600.0; });
    });
    te.add(fmt::format("eps_{}_z sigma RMS [deg/h]", imu_names[k]), est_res,
           [k](const std::vector<EstimatorResult>& rs) {
             return bench::rms_of(rs, [k](const EstimatorResult& r) { return r.eps_sigma[k] / kDeg * 3600.0; });
           });
    te.add(fmt::format("eps_{}_z err/sigma RMS", imu_names[k]), est_res, [k](const std::vector<EstimatorResult>& rs) {
      return bench::rms_of(rs, [k](const EstimatorResult& r) { return r.eps_err[k] / r.eps_sigma[k]; });
    });
  }
  std::string json_out;
  if (!end_only) t.print(json, "alignment", json_out);
  te.print(json, "estimator alignment (heading given off by N(0, 1 deg); ER: Earth-rate update while still)", json_out);
  if (json) std::printf("{%s}\n", json_out.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return twinspin::guarded_main("bench_alignment", run_main, argc, argv); }
