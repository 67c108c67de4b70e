// twinspin-covariance: the error filter's covariance analysis (docs/observability.md).
//
//   twinspin-covariance [--scenario paper|still] [--duration-s T] [--gyro-sigma-dps LIST]
//                       [--encoder-sigma-deg LIST] [--rig-errors on|off] [--earth-rate on|off]
//                       [--json] ...
//
// Propagates only the filter's covariance (its own StepModel and covariance step,
// linearised at the true trajectory, noise-free readings made into the filter's input by
// the estimator's code; no Monte Carlo) and prints the 1-sigma of every state after T s
// for each point of a gyro-noise x encoder-noise grid, marking the states the scenario
// does not observe; with the real-rig states also the part of G common to both IMUs
// (gs_common), and with --earth-rate on the estimator's Earth-rate update while still.
//
// Exit codes: 0 ok; 1 the recursion failed (a variance not finite or negative);
// 2 bad arguments.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <unistd.h>

#include "common/guarded_main.h"
#include "fusion/units.h"
#include "tools/lib/covariance_analysis.h"
#include "tools/lib/progress.h"
#include "tools/lib/state_units.h"

namespace {

using namespace twinspin;
using namespace twinspin::tools;

constexpr int kExitOk = 0;
constexpr int kExitFailed = 1;
constexpr int kExitBadArguments = 2;

struct Settings {
  TrajectoryOptions trajectory;
  std::vector<double> gyro_dps = {0.01, 0.02, 0.03, 0.04, 0.05};
  std::vector<double> encoder_deg = {0.01, 0.02, 0.036, 0.05, 0.075, 0.1};
  std::vector<double> at = {0.04, 0.036};  // gyro deg/s, encoder deg
  double theta_dps2_rthz = ErrorFilterOptions{}.theta / kDeg;
  double encoder_quantum_deg = 0.0;
  double unobservable_ratio = 0.9;
  std::vector<std::string> grid_of = {"eps_a_z", "ca_22"};
  std::vector<double> times_s;  // snapshots of the reference point
  bool rig_errors = ErrorFilterOptions{}.rig_errors;
  RecursionUpdates updates;
  bool json = false;
};

/// One point of the grid (or the reference point) and its result.
struct Point {
  double gyro_dps = 0.0;
  double encoder_deg = 0.0;
  std::vector<StateSigma> states;
  Vec3 attitude = Vec3::Zero();  // rad
};

/// The reference point's sigmas at a time of --times-s.
struct Snapshot {
  double t = 0.0;  // s
  std::vector<StateSigma> states;
};

// Every state's sigma and, derived from them, the part of G the gyro difference cannot see.
std::vector<StateSigma> sigmas(const CovarianceResult& r) {
  std::vector<StateSigma> out = state_sigmas(r);
  out.push_back(common_g_sensitivity_sigma(r));
  return out;
}

const char* on_off(bool on) { return on ? "on" : "off"; }

double shown(const StateSigma& s, double si) { return si / display_unit(s.name).si_per_unit; }

// A value in JSON (null when not finite) and in a table ("-").
std::string number(double v) { return std::isfinite(v) ? fmt::format("{:.4g}", v) : "null"; }
std::string cell(double v, const char* format = "{:.4g}") {
  return std::isfinite(v) ? fmt::format(fmt::runtime(format), v) : "-";
}

// How a state fared over the whole grid.
enum class Verdict { kObservable, kPartly, kUnobservable, kInactive };
Verdict verdict(const std::vector<Point>& grid, std::size_t state, double ratio) {
  if (!grid.front().states[state].active()) return Verdict::kInactive;
  std::size_t n_unobs = 0;
  for (const Point& p : grid) n_unobs += p.states[state].unobservable(ratio) ? 1 : 0;
  if (n_unobs == 0) return Verdict::kObservable;
  return n_unobs == grid.size() ? Verdict::kUnobservable : Verdict::kPartly;
}
const char* to_string(Verdict v) {
  switch (v) {
    case Verdict::kObservable: return "observable";
    case Verdict::kPartly: return "partly";
    case Verdict::kUnobservable: return "unobservable";
    case Verdict::kInactive: return "inactive";
  }
  return "";
}

std::string scenario_text(const TrajectoryOptions& t) {
  if (t.scenario == CovarianceScenario::kStill) return "still base";
  return fmt::format("paper scenario ({:g} s still, then the motion of MODEL.md §10{})", t.still_duration,
                     t.duration > t.still_duration ? "" : "; T ends before it");
}

void print_over_time(const Point& ref, const std::vector<Snapshot>& snaps, double duration) {
  std::printf("\n1-sigma at gyro %g deg/s, encoder %g deg over time (s):\n%-10s %-8s %10s", ref.gyro_dps,
              ref.encoder_deg, "state", "unit", "prior");
  for (const Snapshot& sn : snaps) std::printf(" %10g", sn.t);
  std::printf(" %10g\n", duration);
  for (std::size_t i = 0; i < ref.states.size(); ++i) {
    const StateSigma& r = ref.states[i];
    std::printf("%-10s %-8s %10s", r.name.c_str(), std::string(display_unit(r.name).label).c_str(),
                cell(shown(r, r.prior)).c_str());
    for (const Snapshot& sn : snaps) std::printf(" %10s", cell(shown(r, sn.states[i].sigma)).c_str());
    std::printf(" %10s\n", cell(shown(r, r.sigma)).c_str());
  }
}

void print_text(const Settings& s, const std::vector<Point>& grid, const Point& ref,
                const std::vector<Snapshot>& snaps) {
  const auto& t = s.trajectory;
  std::printf("twinspin-covariance: %s, T = %g s at %g Hz, theta %g deg/s^2/sqrt(Hz), %s\n", scenario_text(t).c_str(),
              t.duration, t.rate_hz, s.theta_dps2_rthz,
              t.error_seed ? fmt::format("linearised at the Table 1 errors of seed {}", *t.error_seed).c_str()
                           : "linearised at an ideal rig");
  std::printf("rig-error states (G_A, G_B, tau) %s, Earth-rate update while still %s, smoothing half window %g s\n",
              on_off(s.rig_errors), on_off(s.updates.earth_rate), t.smoothing_half_window);
  std::printf("grid: gyro sigma %s deg/s (per sample at 100 Hz) x encoder sigma %s deg (quantisation %g deg)\n\n",
              fmt::format("{}", fmt::join(s.gyro_dps, ", ")).c_str(),
              fmt::format("{}", fmt::join(s.encoder_deg, ", ")).c_str(), s.encoder_quantum_deg);
  std::printf("1-sigma after %g s at gyro %g deg/s, encoder %g deg; min and max over the grid:\n", t.duration,
              ref.gyro_dps, ref.encoder_deg);
  std::printf("%-10s %-8s %10s %10s %8s %10s %10s  %s\n", "state", "unit", "prior", "sigma", "/prior", "grid min",
              "grid max", "over the grid");
  for (std::size_t i = 0; i < ref.states.size(); ++i) {
    const StateSigma& r = ref.states[i];
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const Point& p : grid) {
      lo = std::min(lo, p.states[i].sigma);
      hi = std::max(hi, p.states[i].sigma);
    }
    std::printf("%-10s %-8s %10s %10s %8s %10s %10s  %s\n", r.name.c_str(),
                std::string(display_unit(r.name).label).c_str(), cell(shown(r, r.prior)).c_str(),
                cell(shown(r, r.sigma)).c_str(), cell(r.sigma / r.prior, "{:.3f}").c_str(), cell(shown(r, lo)).c_str(),
                cell(shown(r, hi)).c_str(), to_string(verdict(grid, i, s.unobservable_ratio)));
  }
  std::printf("%s (psi E, N, U): %.4g, %.4g, %.4g deg\n",
              s.updates.earth_rate ? "attitude error from the levelled start" : "attitude error the gyros add",
              ref.attitude.x() / kDeg, ref.attitude.y() / kDeg, ref.attitude.z() / kDeg);
  std::printf(
      "(unobservable: sigma >= %g of the prior at every grid point; partly: at some; inactive: prior 0, switched "
      "off; gs_common: the mean of the six diagonal entries of G_A, G_B, MODEL.md §11)\n",
      s.unobservable_ratio);
  if (!snaps.empty()) print_over_time(ref, snaps, t.duration);

  for (const std::string& name : s.grid_of) {
    const auto it =
        std::find_if(ref.states.begin(), ref.states.end(), [&](const StateSigma& x) { return x.name == name; });
    const auto i = static_cast<std::size_t>(it - ref.states.begin());
    std::printf("\n%s, %s: rows gyro sigma (deg/s), columns encoder sigma (deg)\n%8s", name.c_str(),
                std::string(display_unit(name).label).c_str(), "");
    for (double e : s.encoder_deg) std::printf(" %9g", e);
    std::printf("\n");
    for (std::size_t g = 0; g < s.gyro_dps.size(); ++g) {
      std::printf("%8g", s.gyro_dps[g]);
      for (std::size_t e = 0; e < s.encoder_deg.size(); ++e) {
        const StateSigma& x = grid[g * s.encoder_deg.size() + e].states[i];
        std::printf(" %9s", cell(shown(x, x.sigma)).c_str());
      }
      std::printf("\n");
    }
  }
}

// ", " before every element of a JSON list but the first.
const char* separator(std::size_t i) { return i > 0 ? ", " : ""; }

std::string sigmas_json(const std::vector<StateSigma>& states) {
  std::string out = "{";
  for (std::size_t i = 0; i < states.size(); ++i)
    out += fmt::format(R"({}"{}": {})", separator(i), states[i].name, number(shown(states[i], states[i].sigma)));
  return out + "}";
}

std::string point_json(const Point& p) {
  return fmt::format(
      R"({{"gyro_sigma_dps": {}, "encoder_sigma_deg": {}, "sigma": {}, "attitude_sigma_deg": [{}, {}, {}]}})",
      p.gyro_dps, p.encoder_deg, sigmas_json(p.states), number(p.attitude.x() / kDeg), number(p.attitude.y() / kDeg),
      number(p.attitude.z() / kDeg));
}

void print_json(const Settings& s, const std::vector<Point>& grid, const Point& ref,
                const std::vector<Snapshot>& snaps) {
  const auto& t = s.trajectory;
  std::string out = fmt::format(
      R"({{"scenario": "{}", "duration_s": {}, "still_s": {}, "rate_hz": {}, "theta_dps2_rthz": {}, )"
      R"("encoder_quantum_deg": {}, "error_seed": {}, "unobservable_ratio": {}, "rig_errors": {}, )"
      R"("earth_rate_update": {}, "smoothing_half_window_s": {}, "states": [)",
      to_string(t.scenario), t.duration, t.scenario == CovarianceScenario::kPaper ? t.still_duration : t.duration,
      t.rate_hz, s.theta_dps2_rthz, s.encoder_quantum_deg, t.error_seed ? std::to_string(*t.error_seed) : "null",
      s.unobservable_ratio, s.rig_errors, s.updates.earth_rate, t.smoothing_half_window);
  for (std::size_t i = 0; i < ref.states.size(); ++i) {
    const StateSigma& r = ref.states[i];
    out += fmt::format(R"({}{{"name": "{}", "unit": "{}", "prior": {}, "verdict": "{}"}})", separator(i), r.name,
                       display_unit(r.name).label, number(shown(r, r.prior)),
                       to_string(verdict(grid, i, s.unobservable_ratio)));
  }
  out += R"(], "reference": )" + point_json(ref) + R"(, "reference_over_time": [)";
  for (std::size_t i = 0; i < snaps.size(); ++i)
    out += fmt::format(R"({}{{"t_s": {}, "sigma": {}}})", separator(i), snaps[i].t, sigmas_json(snaps[i].states));
  out += R"(], "grid": [)";
  for (std::size_t i = 0; i < grid.size(); ++i) out += separator(i) + point_json(grid[i]);
  out += "]}\n";
  std::fputs(out.c_str(), stdout);
}

// Positive, finite values, or a message naming the option.
std::optional<std::string> check_positive(const char* option, const std::vector<double>& v) {
  for (double x : v)
    if (!(x > 0.0) || !std::isfinite(x)) return fmt::format("{}: {} is not a positive number", option, x);
  return std::nullopt;
}

std::optional<std::string> check(const Settings& s) {
  if (auto e = check_positive("--gyro-sigma-dps", s.gyro_dps)) return e;
  if (auto e = check_positive("--encoder-sigma-deg", s.encoder_deg)) return e;
  if (auto e = check_positive("--at", s.at)) return e;
  if (!(s.theta_dps2_rthz >= 0.0) || !std::isfinite(s.theta_dps2_rthz))
    return "--theta-dps2-rthz: must be a non-negative number";
  if (!(s.encoder_quantum_deg >= 0.0) || !std::isfinite(s.encoder_quantum_deg))
    return "--encoder-quantum-deg: must be a non-negative number";
  if (!(s.unobservable_ratio > 0.0 && s.unobservable_ratio <= 1.0)) return "--unobservable-ratio: must be in (0, 1]";
  for (std::size_t i = 0; i < s.times_s.size(); ++i) {
    const double t = s.times_s[i];
    if (!(t > 0.0 && t < s.trajectory.duration) || (i > 0 && !(t > s.times_s[i - 1])))
      return fmt::format("--times-s: {} is not ascending inside (0, --duration-s)", t);
  }
  for (const std::string& name : s.grid_of) {
    const auto& names = state::names();
    if (std::find(names.begin(), names.end(), name) == names.end())
      return fmt::format("--grid-of: no state named '{}' (names as in the estimates CSV: eps_a_z, ca_22, ...)", name);
  }
  return std::nullopt;
}

int run(int argc, char** argv) {
  CLI::App app{
      "The error filter's covariance analysis: propagates only its covariance (the filter's own\n"
      "step model and Riccati recursion, linearised at the true trajectory of the scenario with\n"
      "noise-free readings; no Monte Carlo) and prints the 1-sigma of every state after T s for a\n"
      "grid of gyro noise x encoder noise. A state whose sigma stays at or above\n"
      "--unobservable-ratio of its prior is unobservable in that scenario.\n"
      "Units: gyro noise sigma in deg/s per sample at 100 Hz (Table 1: 0.033; the filter's\n"
      "density is sigma / 10 deg/s/sqrt(Hz) at any rate), encoder noise in deg, times in s,\n"
      "theta in deg/s^2/sqrt(Hz). Output: biases eps_* in deg/h, scale errors (ca_11, ca_22, ...)\n"
      "in ppm, misalignments (ca_12, ...), delta and table angles in arcmin, attitude in deg;\n"
      "a state the program does not know is printed in SI. Priors: Table 1 (MODEL.md §4).\n"
      "With the real-rig states (MODEL.md §11; --rig-errors, on as in the estimator) the\n"
      "g-sensitivities gs_* are in deg/s/g, tau_b in ms, and gs_common is the part of G common\n"
      "to both IMUs, which the gyro difference cannot see; --earth-rate on adds the estimator's\n"
      "Earth-rate update while the body is still, which measures it.\n"
      "Exit codes: 0 ok, 1 the recursion failed (a variance not finite), 2 bad arguments.",
      "twinspin-covariance"};
  Settings s;
  std::string scenario = "paper";
  std::optional<std::uint64_t> seed;
  app.add_option("--scenario", scenario, "paper (still, then the motion of MODEL.md §10) or still")
      ->check(CLI::IsMember({"paper", "still"}))
      ->capture_default_str();
  app.add_option("--duration-s", s.trajectory.duration, "run length T, s")->capture_default_str();
  app.add_option("--still-s", s.trajectory.still_duration, "the paper scenario's still part, s")->capture_default_str();
  app.add_option("--rate-hz", s.trajectory.rate_hz, "filter step rate, Hz (100 .. 1000)")->capture_default_str();
  app.add_option("--gyro-sigma-dps", s.gyro_dps, "gyro white noise per sample at 100 Hz, deg/s (list)")
      ->delimiter(',')
      ->capture_default_str();
  app.add_option("--encoder-sigma-deg", s.encoder_deg, "encoder white noise, deg (list)")
      ->delimiter(',')
      ->capture_default_str();
  app.add_option("--at", s.at, "the point of the per-state table: gyro deg/s,encoder deg")
      ->delimiter(',')
      ->expected(2)
      ->capture_default_str();
  app.add_option("--theta-dps2-rthz", s.theta_dps2_rthz, "bias random-walk intensity theta, deg/s^2/sqrt(Hz)")
      ->capture_default_str();
  app.add_option("--encoder-quantum-deg", s.encoder_quantum_deg,
                 "encoder quantisation step, deg (0: the encoder sigma is the whole white error, as in the thesis)")
      ->capture_default_str();
  app.add_option("--error-seed", seed, "linearise at the Table 1 errors drawn from this seed (default: an ideal rig)");
  app.add_option("--unobservable-ratio", s.unobservable_ratio,
                 "sigma / prior at or above which a state counts as unobservable")
      ->capture_default_str();
  app.add_option("--grid-of", s.grid_of, "states whose sigma is printed as a gyro x encoder grid (text output)")
      ->delimiter(',')
      ->capture_default_str();
  app.add_option("--times-s", s.times_s, "also the reference point's sigmas at these times, s (list, ascending, < T)")
      ->delimiter(',');
  std::string rig_errors = on_off(s.rig_errors), earth_rate = on_off(s.updates.earth_rate);
  app.add_option("--rig-errors", rig_errors,
                 "on: the filter's real-rig states G_A, G_B, tau (MODEL.md §11), as the estimator runs; off: the "
                 "thesis' 27 states")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  app.add_option("--earth-rate", earth_rate,
                 "on: the estimator's Earth-rate update after every step while the body is still (psi then starts at "
                 "the levelling and heading sigmas)")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  app.add_option("--smoothing-s", s.trajectory.smoothing_half_window,
                 "the estimator's smoothing half window for the readings inside F, s (0: raw, no rate derivative)")
      ->capture_default_str();
  app.add_flag("--json", s.json, "print one JSON object (all states at every grid point) instead of tables");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kExitOk : kExitBadArguments;
  }
  s.trajectory.scenario = *covariance_scenario_from_string(scenario);
  s.rig_errors = rig_errors == "on";
  s.updates.earth_rate = earth_rate == "on";
  s.trajectory.error_seed = seed;
  if (s.trajectory.scenario == CovarianceScenario::kStill) s.trajectory.still_duration = s.trajectory.duration;
  if (const auto e = check(s)) {
    std::fprintf(stderr, "twinspin-covariance: %s\n", e->c_str());
    return kExitBadArguments;
  }

  ErrorFilterOptions base;
  base.theta = s.theta_dps2_rthz * kDeg;
  base.encoder_quantum = s.encoder_quantum_deg * kDeg;
  base.rig_errors = s.rig_errors;
  std::vector<Point> points;
  for (double g : s.gyro_dps)
    for (double e : s.encoder_deg) points.push_back({g, e, {}, Vec3::Zero()});
  points.push_back({s.at[0], s.at[1], {}, Vec3::Zero()});  // the reference point, last
  std::vector<ErrorFilterOptions> filters;
  filters.reserve(points.size());
  for (const Point& p : points) filters.push_back(with_noise(base, {p.gyro_dps * kDeg, p.encoder_deg * kDeg}));

  std::vector<CovarianceResult> results;
  std::vector<Snapshot> snaps;
  try {
    Progress progress("covariance", 1.0);
    auto observe = [&](double t, std::size_t done, std::size_t total, const std::vector<CovarianceRecursion>& rec) {
      progress.update(static_cast<double>(done) / static_cast<double>(total));
      if (snaps.size() < s.times_s.size() && t >= s.times_s[snaps.size()] - 1e-9)
        snaps.push_back({t, sigmas({rec.back().P0(), rec.back().P()})});
    };
    results = propagate(s.trajectory, filters, s.updates, observe);
    progress.finish();
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "twinspin-covariance: bad scenario (--duration-s, --still-s, --rate-hz, --smoothing-s): %s\n",
                 e.what());
    return kExitBadArguments;
  }
  bool finite = true;
  for (std::size_t i = 0; i < points.size(); ++i) {
    points[i].states = sigmas(results[i]);
    points[i].attitude = attitude_sigma(results[i]);
    for (const StateSigma& x : points[i].states) finite = finite && std::isfinite(x.sigma);
    finite = finite && points[i].attitude.allFinite();
  }
  const Point ref = points.back();
  points.pop_back();
  if (s.json) {
    print_json(s, points, ref, snaps);
  } else {
    print_text(s, points, ref, snaps);
  }
  if (!finite) {
    std::fprintf(stderr, "twinspin-covariance: a variance became negative or not finite (printed as null)\n");
    return kExitFailed;
  }
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) { return twinspin::guarded_main("twinspin-covariance", run, argc, argv); }
