// bench/gnss: the GNSS-aided mode (MODEL.md §8, eq. (7)) on the paper scenario (§10):
// GNSS velocity (sigma 0.1 m/s) at 1 and 10 Hz against the autonomous mode, one run with
// outliers, and one where the fixes stop for the last 10 minutes (back to autonomous).
// Prints a table (--json for programs): heading, pitch and roll error RMS and the reported
// sigma during the motion (t >= still + 60 s, while aided for the outage run: before the
// outage), at the end, and the GNSS counters. The initial heading given to the estimator
// is off by a draw of its 1 deg sigma per seed (the same draw for every variant).
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "bench/support/simulated_runs.h"
#include "bench/support/table.h"
#include "common/guarded_main.h"
#include "fusion/twin_estimator.h"
#include "sensors/sim/gnss_simulator.h"

namespace twinspin {
namespace {

struct Variant {
  std::string name;
  sim::GnssOptions gnss;  // rate 0 = autonomous
};

struct Simulated {
  bench::SimulatedRun run;
  std::vector<sim::Position> position;
};

Simulated simulate(const sim::SimOptions& o) {
  sim::RigSimulator rig(o);
  Simulated d;
  d.run.samples.reserve(rig.sample_count());
  d.run.truth.reserve(rig.sample_count());
  d.position.reserve(rig.sample_count());
  SyncedSample s;
  TruthRow t;
  sim::TruthRates rates;
  while (rig.next(s, t, rates)) {
    d.run.samples.push_back(s);
    d.run.truth.push_back(t);
    d.position.push_back(rates.position);
  }
  return d;
}

struct Result {
  double sq[3] = {};      // heading, pitch, roll: sum of squared errors during the motion, rad^2
  double sig_sq[3] = {};  // and of the reported sigma^2
  std::size_t n = 0;
  double end_err[3] = {};  // at the end, rad
  double end_sig[3] = {};
  EstimatorStats stats;
  std::uint64_t outliers = 0;
};

Result run(const Simulated& d, const Variant& v, double motion_start, double motion_end, std::uint64_t seed,
           double heading_error) {
  // The given initial heading is off by a draw of its sigma (the simulated one is 0).
  EstimatorOptions o;
  o.initial_heading = heading_error;
  TwinEstimator est(o);
  sim::GnssSimulator rx(v.gnss, seed + 1000);
  Result r;
  Estimate e;
  GnssFix fix;
  for (std::size_t k = 0; k < d.run.samples.size(); ++k) {
    const SyncedSample& s = d.run.samples[k];
    const TruthRow& tr = d.run.truth[k];
    if (v.gnss.rate_hz > 0.0 && rx.sample(s.t, d.position[k], tr.v_n.value_or(Vec3::Zero()), fix)) est.add_gnss(fix);
    est.process(s, e);
    if (s.t >= motion_start && s.t < motion_end) {
      const double err[3] = {wrap_pi(e.euler.heading - tr.euler.heading), wrap_pi(e.euler.pitch - tr.euler.pitch),
                             wrap_pi(e.euler.roll - tr.euler.roll)};
      const double sig[3] = {e.sigma_euler.heading, e.sigma_euler.pitch, e.sigma_euler.roll};
      for (int i = 0; i < 3; ++i) {
        r.sq[i] += err[i] * err[i];
        r.sig_sq[i] += sig[i] * sig[i];
      }
      ++r.n;
    }
  }
  const TruthRow& tr = d.run.truth.back();
  r.end_err[0] = wrap_pi(e.euler.heading - tr.euler.heading);
  r.end_err[1] = wrap_pi(e.euler.pitch - tr.euler.pitch);
  r.end_err[2] = wrap_pi(e.euler.roll - tr.euler.roll);
  r.end_sig[0] = e.sigma_euler.heading;
  r.end_sig[1] = e.sigma_euler.pitch;
  r.end_sig[2] = e.sigma_euler.roll;
  r.stats = est.stats();
  r.outliers = rx.outliers();
  return r;
}

}  // namespace
}  // namespace twinspin

namespace {

int run_main(int argc, char** argv) {
  using namespace twinspin;
  CLI::App app{
      "The GNSS-aided mode (MODEL.md §8) on the paper scenario (§10): heading, pitch, roll errors (RMS over\n"
      "the motion and the seeds) and the reported sigma, aided at 1 and 10 Hz against autonomous, with\n"
      "outliers, and after a 10-minute outage at the end. Angles in degrees. Exit codes: 0 done, 2 bad arguments."};
  int seeds = 4, threads = 2;
  double motion = 1800.0, sigma_v = 0.1, outlier_p = 0.05;
  bool json = false;
  app.add_option("--seeds", seeds, "Monte Carlo runs (seeds 1..N), default 4")->check(CLI::PositiveNumber);
  app.add_option("--motion", motion,
                 "motion after the 600 s still period, s (default 1800; the outage is its last 600 s)")
      ->check(CLI::Range(900.0, 36000.0));
  app.add_option("--sigma-v", sigma_v, "GNSS velocity sigma per component, m/s (default 0.1)")
      ->check(CLI::Range(0.01, 1.0));
  app.add_option("--outlier-prob", outlier_p, "outlier probability per fix in the outlier run (default 0.05)")
      ->check(CLI::Range(0.0, 0.5));
  app.add_option("--threads", threads, "worker threads (default 2)")->check(CLI::Range(1, 64));
  app.add_flag("--json", json, "print the results as one JSON object");
  CLI11_PARSE(app, argc, argv);

  const double still = 600.0, duration = still + motion, outage_start = duration - 600.0;
  auto gnss = [&](double rate, double outliers, bool outage) {
    sim::GnssOptions g;
    g.rate_hz = rate;
    g.sigma_v = sigma_v;
    g.outlier_probability = outliers;
    if (outage) g.outages = {{outage_start, duration + 1.0}};
    return g;
  };
  const std::vector<Variant> variants = {{"autonomous", gnss(0.0, 0.0, false)},
                                         {"gnss-1hz", gnss(1.0, 0.0, false)},
                                         {"gnss-10hz", gnss(10.0, 0.0, false)},
                                         {"10hz-outliers", gnss(10.0, outlier_p, false)},
                                         {"1hz-outage", gnss(1.0, 0.0, true)}};
  std::vector<std::vector<Result>> res(variants.size(), std::vector<Result>(static_cast<std::size_t>(seeds)));
  bench::for_each_seed(seeds, threads, "gnss", [&](int seed) {
    sim::SimOptions so;
    so.seed = static_cast<std::uint64_t>(seed) + 1;
    so.duration = duration;
    so.profile.still_duration = still;
    const Simulated d = simulate(so);
    std::mt19937_64 rng(so.seed);
    const double heading_error = EstimatorOptions{}.initial_heading_sigma * std::normal_distribution<double>()(rng);
    for (std::size_t v = 0; v < variants.size(); ++v) {
      // The outage run's "during the motion" is the aided part before the outage.
      const double end = variants[v].gnss.outages.empty() ? duration : outage_start;
      res[v][static_cast<std::size_t>(seed)] = run(d, variants[v], still + 60.0, end, so.seed, heading_error);
    }
  });

  bench::Table t;
  for (const auto& v : variants) t.columns.push_back(v.name);
  const char* axis[3] = {"heading", "pitch", "roll"};
  // RMS over the motion samples of all runs of a per-run sum of squares (rad^2) -> deg.
  auto pooled_rms_deg = [](double(Result::*sums)[3], int i) {
    return [sums, i](const std::vector<Result>& rs) {
      double s = 0.0;
      std::size_t n = 0;
      for (const auto& r : rs) {
        s += (r.*sums)[i];
        n += r.n;
      }
      return std::sqrt(s / static_cast<double>(n)) / kDeg;
    };
  };
  for (int i = 0; i < 3; ++i) {
    t.add(fmt::format("{} RMS motion [deg]", axis[i]), res, pooled_rms_deg(&Result::sq, i));
    t.add(fmt::format("{} sigma RMS motion [deg]", axis[i]), res, pooled_rms_deg(&Result::sig_sq, i));
  }
  for (int i = 0; i < 3; ++i) {
    t.add(fmt::format("{} error at end RMS [deg]", axis[i]), res, [i](const std::vector<Result>& rs) {
      return bench::rms_of(rs, [i](const Result& r) { return r.end_err[i] / kDeg; });
    });
    t.add(fmt::format("{} sigma at end RMS [deg]", axis[i]), res, [i](const std::vector<Result>& rs) {
      return bench::rms_of(rs, [i](const Result& r) { return r.end_sig[i] / kDeg; });
    });
  }
  auto mean_count = [&](const std::string& name, auto get) {
    t.add(name, res, [get](const std::vector<Result>& rs) {
      double s = 0.0;
      for (const auto& r : rs) s += static_cast<double>(get(r));
      return s / static_cast<double>(rs.size());
    });
  };
  mean_count("fixes used (mean per run)", [](const Result& r) { return r.stats.gnss_used; });
  mean_count("rejected by the gate", [](const Result& r) { return r.stats.gnss_rejected_gate; });
  mean_count("outliers simulated", [](const Result& r) { return r.outliers; });

  if (!json) {
    std::printf(
        "paper scenario, %d seeds, 600 s still + %.0f s motion, GNSS velocity sigma %.3g m/s; outage = the last 600 "
        "s;\ninitial heading off by N(0, 1 deg); motion = t >= 660 s (outage run: until the outage)\n",
        seeds, motion, sigma_v);
  }
  bench::print_only_table(t, json, "gnss");
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return twinspin::guarded_main("bench_gnss", run_main, argc, argv); }
