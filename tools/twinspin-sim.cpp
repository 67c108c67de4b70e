// twinspin-sim: simulate the rig (two IMUs on two turntables) and write the interchange
// files of DATA-FORMATS.md.
//
//   twinspin-sim -o PREFIX [--scenario paper|still|turns|random] [--duration S] [--rate HZ]
//                [--seed N] [--lat-deg DEG] [--heading-deg DEG] [--theta DEG/S^2/SQRT(HZ)]
//                [--no-errors] [--table-a sine|constant|stopped] [--table-b ...]
//                [--table-rate-dps DEG/S] [--encoder-harmonics-deg K:A:B ...]
//                [--rig paper|realistic] [--gyro-g-sensitivity-dpsg S] [--time-offset-b-ms T]
//                [--time-offset-b-drift-ppm D] [--table-ripple-deg A] [--table-ripple-hz F]
//
// Writes PREFIX.samples.csv, PREFIX.truth.csv and PREFIX.truth.yaml.
// Exit codes: 0 ok; 1 an output file could not be written; 2 bad arguments.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "common/guarded_main.h"
#include "config/table_law.h"
#include "fusion/units.h"
#include "sensors/csv/csv_table.h"
#include "sensors/csv/gnss_csv.h"
#include "sensors/csv/samples_csv.h"
#include "sensors/csv/truth_csv.h"
#include "sensors/csv/truth_yaml.h"
#include "sensors/sim/gnss_simulator.h"
#include "sensors/sim/rig_simulator.h"
#include "tools/lib/progress.h"

namespace {

using twinspin::kDeg;
using twinspin::kDph;
using Law = twinspin::motor::ModulationLaw;

constexpr int kExitOk = 0;
constexpr int kExitWriteError = 1;
constexpr int kExitBadArguments = 2;

/// "K:A:B" (harmonic number, cosine and sine coefficient in degrees) -> EncoderHarmonic.
twinspin::sim::EncoderHarmonic parse_harmonic(const std::string& text) {
  const auto c1 = text.find(':');
  const auto c2 = c1 == std::string::npos ? std::string::npos : text.find(':', c1 + 1);
  if (c2 == std::string::npos || text.find(':', c2 + 1) != std::string::npos) {
    throw std::invalid_argument("--encoder-harmonics-deg: '" + text + "' is not K:A:B");
  }
  const std::string ks = text.substr(0, c1), as = text.substr(c1 + 1, c2 - c1 - 1), bs = text.substr(c2 + 1);
  const auto k = twinspin::csv::parse_double(ks);
  const auto a = twinspin::csv::parse_double(as);
  const auto b = twinspin::csv::parse_double(bs);
  if (!k || !a || !b || *k < 1.0 || *k > 1000.0 || std::floor(*k) != *k) {
    throw std::invalid_argument("--encoder-harmonics-deg: '" + text +
                                "' needs an integer K in [1, 1000] and numbers A, B (degrees)");
  }
  return twinspin::sim::EncoderHarmonic{static_cast<int>(*k), *a * kDeg, *b * kDeg};
}

Law make_law(Law::Kind kind, double rate_rad_s) {
  Law law;  // default sine: (pi/2) sin(2 pi t / 20 s)
  law.kind = kind;
  law.rate = rate_rad_s;
  return law;
}

void print_settings(const twinspin::sim::RigSimulator& sim, const std::string& prefix) {
  const twinspin::sim::SimOptions& o = sim.options();
  const twinspin::TruthConstants& c = sim.constants();
  std::printf("twinspin-sim: scenario %s, %zu rows at %.6g Hz (%.6g s), seed %llu\n", sim.profile().name().data(),
              sim.sample_count(), o.rate_hz, static_cast<double>(sim.sample_count()) / o.rate_hz,
              static_cast<unsigned long long>(o.seed));
  std::printf("  site: lat %.6f deg, height %.1f m; initial heading %.4g deg; still for %.6g s\n", o.lat / kDeg,
              o.height, o.profile.initial.heading / kDeg, o.profile.still_duration);
  std::printf("  table A: %s\n  table B: %s\n", twinspin::config::describe(o.table_a).c_str(),
              twinspin::config::describe(o.table_b).c_str());
  if (!o.errors_enabled) {
    std::printf("  sensors: ideal (--no-errors)\n");
  } else {
    const double f = std::sqrt(o.rate_hz / o.noise_reference_rate_hz);
    std::printf("  gyro noise %.4g deg/s, accel noise %.4g m/s^2 per sample at %.6g Hz; theta %.4g deg/s^2/sqrt(Hz)\n",
                o.gyro_noise_a.x() * f / kDeg, o.accel_noise_a.x() * f, o.rate_hz, c.theta / kDeg);
    std::printf("  encoder noise %.4g deg, resolution %.4g deg, harmonics A %zu, B %zu\n", o.encoder_noise / kDeg,
                o.encoder_resolution / kDeg, o.encoder_harmonics_a.size(), o.encoder_harmonics_b.size());
    std::printf("  drawn: delta %.4f deg; eps_A0 [%.2f %.2f %.2f] deg/h, eps_B0 [%.2f %.2f %.2f] deg/h\n",
                c.delta / kDeg, sim.imu_a_errors().gyro_bias0.x() / kDph, sim.imu_a_errors().gyro_bias0.y() / kDph,
                sim.imu_a_errors().gyro_bias0.z() / kDph, sim.imu_b_errors().gyro_bias0.x() / kDph,
                sim.imu_b_errors().gyro_bias0.y() / kDph, sim.imu_b_errors().gyro_bias0.z() / kDph);
  }
  const bool g_on = c.gs_a.has_value(), tau_on = c.tau_b.has_value(), ripple_on = o.table_ripple_amplitude > 0.0;
  if (!g_on && !tau_on && !ripple_on) {
    std::printf("  real-rig errors (MODEL.md §11): none\n");
  } else {
    std::printf(
        "  real-rig errors (MODEL.md §11): g-sensitivity sigma %.4g deg/s/g; IMU B offset %.4g ms, drift %.4g ppm;"
        " table ripple %.4g deg at %.4g Hz\n",
        o.gyro_g_sensitivity_sigma / twinspin::kDpsPerG, o.time_offset_b * 1e3, o.time_offset_b_drift * 1e6,
        o.table_ripple_amplitude / kDeg, ripple_on ? o.table_ripple_frequency : 0.0);
  }
  std::printf("  output: %s.samples.csv, %s.truth.csv, %s.truth.yaml\n", prefix.c_str(), prefix.c_str(),
              prefix.c_str());
  std::fflush(stdout);
}

}  // namespace

static int run(int argc, char** argv) {
  CLI::App app{
      "Simulate the twinspin rig: two MEMS IMUs on two single-axis turntables (MODEL.md §4, eq. (1)),\n"
      "with the sensor errors of Table 1 drawn from the seed. Writes PREFIX.samples.csv (gyro and\n"
      "accelerometer rows are means over (t_{k-1}, t_k], encoders point samples at t_k),\n"
      "PREFIX.truth.csv and PREFIX.truth.yaml (DATA-FORMATS.md). Rows at t_k = k / rate, k = 1..N.\n"
      "Exit codes: 0 ok, 1 an output file could not be written, 2 bad arguments.",
      "twinspin-sim"};
  std::string prefix;
  std::string scenario = "paper";
  double duration_s = 3600.0, rate_hz = 100.0, lat_deg = 59.94, heading_deg = 0.0;
  double theta_deg = 6e-4, table_rate_dps = 36.0, table_b_phase_deg = 0.0;
  std::optional<double> still_s;
  double speed_mps = 0.0;
  std::vector<double> push;  // still: acceleration m/s^2, start s, duration s
  std::uint64_t seed = 1;
  bool no_errors = false;
  std::string table_a = "sine", table_b = "sine";
  std::vector<std::string> harmonics;
  twinspin::sim::GnssOptions gnss;
  double temp_rate_c_per_h = 0.0, gyro_temp_coeff_dph_per_c = 0.0;
  std::vector<std::string> gnss_outages;
  std::string rig = "paper";
  twinspin::sim::RigErrorSettings rig_errors;

  const std::map<std::string, Law::Kind> kinds = {
      {"sine", Law::Kind::kSine}, {"constant", Law::Kind::kConstantRate}, {"stopped", Law::Kind::kStopped}};

  app.add_option("-o,--output", prefix, "output prefix: writes PREFIX.samples.csv, .truth.csv, .truth.yaml")
      ->required();
  app.add_option("--scenario", scenario,
                 "body motion: paper (MODEL.md §10: still, then 15 deg sines of 14/13/12 s and 30 km/h north), "
                 "still, turns (+-10 deg/s heading turns of 18 s), random (smooth random sines from the seed)")
      ->check(CLI::IsMember({"paper", "still", "turns", "random"}))
      ->capture_default_str();
  app.add_option("--duration", duration_s, "length of the run, s")->check(CLI::Range(1e-3, 1e7))->capture_default_str();
  app.add_option("--rate", rate_hz, "sample rate, Hz, in [100, 1000]")
      ->check(CLI::Range(100.0, 1000.0))
      ->capture_default_str();
  app.add_option("--seed", seed, "random seed (sensor errors, noise, random profile)")->capture_default_str();
  app.add_option("--lat-deg", lat_deg, "site latitude, deg")->check(CLI::Range(-89.0, 89.0))->capture_default_str();
  app.add_option("--heading-deg", heading_deg, "initial heading, deg from North towards East")->capture_default_str();
  app.add_option("--still-duration", still_s, "still period before the motion starts, s (default 600)")
      ->check(CLI::Range(0.0, 1e7));
  app.add_option("--speed", speed_mps, "turns/random: ground speed along the heading, m/s (ramped in over 25 s)")
      ->capture_default_str();
  app.add_option("--push", push,
                 "still: a level acceleration along the heading, A START DURATION (m/s^2, s from the start of the run, "
                 "s); the velocity is held after it")
      ->expected(3);
  app.add_option("--theta", theta_deg, "gyro bias random-walk intensity, deg/s^2/sqrt(Hz)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  app.add_flag("--no-errors", no_errors,
               "ideal sensors: no Table 1 constant errors, bias, noise or encoder error (the real-rig errors, "
               "--rig and the options after it, are set by their own options)");
  app.add_option("--table-a", table_a, "table A law: sine ((pi/2) sin(2 pi t / 20 s)), constant (rate), stopped")
      ->check(CLI::IsMember({"sine", "constant", "stopped"}))
      ->capture_default_str();
  app.add_option("--table-b", table_b, "table B law: sine, constant, stopped")
      ->check(CLI::IsMember({"sine", "constant", "stopped"}))
      ->capture_default_str();
  app.add_option("--table-rate-dps", table_rate_dps, "rate of a 'constant' table law, deg/s")->capture_default_str();
  app.add_option("--table-b-phase-deg", table_b_phase_deg, "phase added to table B's sine argument, deg")
      ->capture_default_str();
  app.add_option("--encoder-harmonics-deg", harmonics,
                 "systematic encoder error of both encoders, harmonics K:A:B meaning A cos(K phi) + B sin(K phi), "
                 "A and B in deg (e.g. 1:0.2:0.1 2:0:0.05); default none");
  app.add_option("--temp-ramp", temp_rate_c_per_h, "IMU temperature ramp, degC per hour (from 25 degC)")
      ->capture_default_str();
  app.add_option(
         "--gyro-temp-coeff", gyro_temp_coeff_dph_per_c,
         "gyro bias temperature coefficient, deg/h per degC, all axes of both IMUs (signs + - + on A, - + + on B)")
      ->capture_default_str();
  app.add_option("--rig", rig,
                 "real-rig errors (MODEL.md §11): paper (none, the thesis' model) or realistic (g-sensitivity "
                 "0.05 deg/s/g per entry, IMU B 2 ms late, table ripple 0.01 deg at 40 Hz); the options below "
                 "override single values")
      ->check(CLI::IsMember({"paper", "realistic"}))
      ->capture_default_str();
  app.add_option("--gyro-g-sensitivity-dpsg", rig_errors.g_sensitivity_dpsg,
                 "gyro g-sensitivity: 1-sigma of every entry of G_A, G_B (J += G f, drawn from the seed), deg/s/g")
      ->check(CLI::Range(0.0, 10.0));
  app.add_option("--time-offset-b-ms", rig_errors.time_offset_b_ms,
                 "time offset of IMU B, ms (positive: its data later than its stamp; its rows are means over "
                 "the shifted interval)")
      ->check(CLI::Range(-1000.0, 1000.0));
  app.add_option("--time-offset-b-drift-ppm", rig_errors.time_offset_b_drift_ppm,
                 "drift of IMU B's time offset, ppm (1 ppm = 1 us per s), the offset staying within +-1 s")
      ->check(CLI::Range(-1000.0, 1000.0));
  app.add_option("--table-ripple-deg", rig_errors.table_ripple_deg,
                 "micro-step ripple of both tables' true angle, amplitude in deg (0 = none)")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--table-ripple-hz", rig_errors.table_ripple_hz, "frequency of the table ripple, Hz (default 40)")
      ->check(CLI::Range(1e-3, 500.0));
  app.add_option("--gnss-rate", gnss.rate_hz, "GNSS fixes per second into PREFIX.gnss.csv; 0 = none")
      ->check(CLI::Range(0.0, 100.0))
      ->capture_default_str();
  app.add_option("--gnss-sigma-v", gnss.sigma_v, "GNSS velocity noise per component, m/s")->capture_default_str();
  app.add_option("--gnss-sigma-p", gnss.sigma_p, "GNSS horizontal position error per axis (wanders over 60 s), m")
      ->capture_default_str();
  app.add_option("--gnss-outage", gnss_outages, "GNSS outage START:END, s (repeatable)");
  app.add_option("--gnss-outlier-prob", gnss.outlier_probability,
                 "probability of an outlier fix (+5 m/s, +50 m 1-sigma)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kExitOk : kExitBadArguments;
  }

  twinspin::sim::SimOptions o;
  try {
    o.seed = seed;
    o.duration = duration_s;
    o.rate_hz = rate_hz;
    o.lat = lat_deg * kDeg;
    o.profile.kind = *twinspin::sim::profile_kind_from_string(scenario);
    o.profile.initial.heading = heading_deg * kDeg;
    if (still_s) o.profile.still_duration = *still_s;
    o.profile.moving_speed = speed_mps;
    if (!push.empty()) {
      if (o.profile.kind != twinspin::sim::ProfileKind::kStill) {
        throw std::invalid_argument("--push: only with --scenario still");
      }
      o.profile.still_accel = push[0];
      o.profile.still_accel_start = push[1];
      o.profile.still_accel_duration = push[2];
    }
    o.theta = theta_deg * kDeg;
    o.errors_enabled = !no_errors;
    o.table_a = make_law(kinds.at(table_a), table_rate_dps * kDeg);
    o.table_b = make_law(kinds.at(table_b), table_rate_dps * kDeg);
    o.table_b.phase = table_b_phase_deg * kDeg;
    for (const std::string& h : harmonics) o.encoder_harmonics_a.push_back(parse_harmonic(h));
    o.encoder_harmonics_b = o.encoder_harmonics_a;
    o.temperature_rate = temp_rate_c_per_h / 3600.0;
    // Fixed per-axis signs (one rig: the same coefficients whatever the seed).
    const double k = gyro_temp_coeff_dph_per_c * kDph;
    o.gyro_temp_coeff_a = k * twinspin::Vec3(1.0, -1.0, 1.0);
    o.gyro_temp_coeff_b = k * twinspin::Vec3(-1.0, 1.0, 1.0);
    rig_errors.preset = *twinspin::sim::rig_preset_from_string(rig);
    rig_errors.apply(o);
    const double tau_end = o.time_offset_b + o.time_offset_b_drift * o.duration;
    if (std::abs(tau_end) > 1.0) {
      throw std::invalid_argument("--time-offset-b-drift-ppm: IMU B's offset reaches " + std::to_string(tau_end) +
                                  " s at the end of the run (--duration); it must stay within +-1 s");
    }
    twinspin::sim::validate(o);
    for (const std::string& text : gnss_outages) {
      const auto colon = text.find(':');
      if (colon == std::string::npos) throw std::invalid_argument("--gnss-outage: '" + text + "' is not START:END");
      gnss.outages.emplace_back(std::stod(text.substr(0, colon)), std::stod(text.substr(colon + 1)));
    }
    twinspin::sim::validate(gnss);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "twinspin-sim: bad argument: %s\n", e.what());
    return kExitBadArguments;
  }

  try {
    twinspin::sim::RigSimulator sim(o);
    print_settings(sim, prefix);
    const auto start = std::chrono::steady_clock::now();

    twinspin::csv::write_truth_yaml(prefix + ".truth.yaml", sim.constants());
    twinspin::csv::SamplesWriter samples(prefix + ".samples.csv");
    twinspin::csv::TruthWriter truth(prefix + ".truth.csv", /*with_velocity=*/true);
    twinspin::tools::Progress progress("twinspin-sim", static_cast<double>(sim.sample_count()));
    std::optional<twinspin::csv::GnssWriter> gnss_out;
    if (gnss.rate_hz > 0.0) gnss_out.emplace(prefix + ".gnss.csv");
    twinspin::sim::GnssSimulator receiver(gnss, seed);
    twinspin::SyncedSample s;
    twinspin::TruthRow r;
    twinspin::sim::TruthRates rates;
    twinspin::GnssFix fix;
    while (sim.next(s, r, rates)) {
      samples.write(s);
      truth.write(r);
      if (gnss_out && receiver.sample(s.t, rates.position, r.v_n.value_or(twinspin::Vec3::Zero()), fix))
        gnss_out->write(fix);
      if ((sim.samples_done() & 1023u) == 0) progress.update(static_cast<double>(sim.samples_done()));
    }
    samples.close();
    truth.close();
    if (gnss_out) {
      gnss_out->close();
      std::printf("twinspin-sim: %llu GNSS fixes (%llu outliers) in %s.gnss.csv\n",
                  static_cast<unsigned long long>(receiver.fixes()),
                  static_cast<unsigned long long>(receiver.outliers()), prefix.c_str());
    }
    progress.finish();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("twinspin-sim: wrote %zu rows in %.2f s\n", sim.samples_done(), wall);
  } catch (const twinspin::csv::FormatError& e) {
    std::fprintf(stderr, "twinspin-sim: %s\n", e.what());
    return kExitWriteError;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "twinspin-sim: bad argument: %s\n", e.what());
    return kExitBadArguments;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "twinspin-sim: %s\n", e.what());
    return kExitWriteError;
  }
  return kExitOk;
}

int main(int argc, char** argv) { return twinspin::guarded_main("twinspin-sim", run, argc, argv); }
