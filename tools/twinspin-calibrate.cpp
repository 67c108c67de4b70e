// twinspin-calibrate: calibration tables from recorded runs, written as estimator-config
// fragments that twinspin-replay --calibration (and the daemon's estimator section) read.
//
//   twinspin-calibrate encoders SAMPLES.csv [-o encoders.yaml] [--harmonics K] [--trend-degree D] [--json]
//     Encoder harmonic error (MODEL.md §9): vehicle still, both tables turning at a constant
//     rate for a few minutes; fitted from the gyro on each table's axis (encoder_calibration.h).
//   twinspin-calibrate temperature SAMPLES.csv [--config FILE] [--from S] [-o temperature.yaml] [--json]
//     Gyro bias temperature coefficients: a normal run (still start for levelling) while the
//     temperature changes; the estimator runs over it and its bias estimates are regressed
//     on the IMU temperatures (temperature_calibration.h).
// Exit codes: 0 both fitted; 1 a fit was refused (the reason is printed); 2 bad arguments
// or a bad input file (file, line, column).
#include <cstdio>
#include <fstream>
#include <string>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "common/guarded_main.h"
#include "config/estimator_config.h"
#include "fusion/encoder_calibration.h"
#include "fusion/error_filter_options.h"
#include "fusion/temperature_calibration.h"
#include "fusion/twin_estimator.h"
#include "fusion/units.h"
#include "sensors/csv/samples_csv.h"
#include "tools/lib/progress.h"

using namespace twinspin;

namespace {

std::string yaml_table(const EncoderCalibrationResult& r) {
  std::string out = "[";
  for (const EncoderHarmonic& h : r.harmonics)
    out += fmt::format("{}[{}, {:.6g}, {:.6g}]", out.size() > 1 ? ", " : "", h.k, h.a / kDeg, h.b / kDeg);
  return out + "]";
}

std::string json_result(const char* name, const EncoderCalibrationResult& r) {
  std::string hs;
  for (const EncoderHarmonic& h : r.harmonics)
    hs += fmt::format("{}{{\"k\": {}, \"a_deg\": {:.6g}, \"b_deg\": {:.6g}}}", hs.empty() ? "" : ", ", h.k, h.a / kDeg,
                      h.b / kDeg);
  return fmt::format(
      "\"{}\": {{\"ok\": {}, \"reason\": \"{}\", \"samples\": {}, \"revolutions\": {:.4g}, \"residual_rms_deg\": "
      "{:.6g}, \"harmonics\": [{}]}}",
      name, r.ok, r.reason, r.samples, r.revolutions, r.residual_rms / kDeg, hs);
}

/// Writes yaml to path (or stdout unless json); false when the file cannot be written.
bool emit(const std::string& yaml, const std::string& path, bool json) {
  if (path.empty()) {
    if (!json) std::fputs(yaml.c_str(), stdout);
    return true;
  }
  std::ofstream out(path);
  out << yaml;
  if (!out) std::fprintf(stderr, "twinspin-calibrate: cannot write %s\n", path.c_str());
  return static_cast<bool>(out);
}

int run_encoders(const std::string& samples_path, const std::string& output_path, EncoderCalibrationOptions o,
                 bool json) {
  EncoderCalibrationResult ra, rb;
  try {
    // First pass: the run's length (the trend's time scale).
    double t_first = 0.0, t_last = 0.0;
    std::size_t n = 0;
    {
      csv::SamplesReader reader(samples_path);
      SyncedSample s;
      while (reader.next(s)) {
        if (n++ == 0) t_first = s.t;
        t_last = s.t;
      }
    }
    o.duration = std::max(t_last - t_first, 1e-3);
    EncoderCalibrator cal_a(o), cal_b(o);
    csv::SamplesReader reader(samples_path);
    tools::Progress progress("calibrate", static_cast<double>(n));
    SyncedSample s;
    std::size_t k = 0;
    while (reader.next(s)) {
      // A sample flagged invalid for an IMU is skipped for that table (its gyro row is missing).
      if (s.valid_a) cal_a.add(s.t, s.gyro_a.y(), s.enc_a);
      if (s.valid_b) cal_b.add(s.t, s.gyro_b.x(), s.enc_b);
      if (++k % 4096 == 0) progress.update(static_cast<double>(k));
    }
    progress.finish();
    ra = cal_a.solve();
    rb = cal_b.solve();
  } catch (const csv::FormatError& e) {
    std::fprintf(stderr, "twinspin-calibrate: %s\n", e.what());
    return 2;
  }

  const std::string yaml = fmt::format(
      "# twinspin-calibrate {}: encoder harmonic error [k, cos deg, sin deg]; residual RMS A {:.4f} deg, B "
      "{:.4f} deg\nencoders:\n  a: {}\n  b: {}\n",
      samples_path, ra.residual_rms / kDeg, rb.residual_rms / kDeg, yaml_table(ra), yaml_table(rb));
  if (ra.ok && rb.ok && !emit(yaml, output_path, json)) return 1;
  if (json) std::printf("{%s, %s}\n", json_result("a", ra).c_str(), json_result("b", rb).c_str());
  for (const auto& [name, r] : {std::pair{"A", &ra}, std::pair{"B", &rb}}) {
    if (!r->ok) std::fprintf(stderr, "twinspin-calibrate: encoder %s: fit refused: %s\n", name, r->reason);
  }
  return ra.ok && rb.ok ? 0 : 1;
}

int run_temperature(const std::string& samples_path, const std::string& output_path, const std::string& config_path,
                    double from_s, bool json) {
  EstimatorOptions options;
  TemperatureRegression reg_a, reg_b;
  try {
    if (!config_path.empty()) options = config::load_estimator_config(config_path);
    reg_a = TemperatureRegression(options.temp_ref);
    reg_b = TemperatureRegression(options.temp_ref);
    csv::SamplesReader reader(samples_path);
    tools::Progress progress("calibrate", static_cast<double>(tools::count_lines_if_terminal(samples_path)));
    TwinEstimator est(options);
    SyncedSample s;
    Estimate e;
    std::size_t k = 0;
    double t0 = 0.0;
    while (reader.next(s)) {
      if (k == 0) t0 = s.t;
      if (est.process(s, e) && s.t - t0 >= from_s && e.mode != Mode::kAlignment) {
        reg_a.add(s.temp_a, e.x.segment<3>(state::kEpsA));
        reg_b.add(s.temp_b, e.x.segment<3>(state::kEpsB));
      }
      if (++k % 4096 == 0) progress.update(static_cast<double>(k));
    }
    progress.finish();
  } catch (const csv::FormatError& e) {
    std::fprintf(stderr, "twinspin-calibrate: %s\n", e.what());
    return 2;
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "twinspin-calibrate: %s\n", e.what());
    return 2;
  }
  const TemperatureFit fa = reg_a.solve(), fb = reg_b.solve();
  // The run's estimates were made with the configured model: the fit is what is left.
  const Vec3 ka = (options.gyro_temp_coeff_a + fa.k) / kDph, kb = (options.gyro_temp_coeff_b + fb.k) / kDph;
  const std::string yaml = fmt::format(
      "# twinspin-calibrate temperature {}: span A {:.1f} degC, B {:.1f} degC\ntemperature:\n  ref_c: {:.6g}\n"
      "  gyro_a_dph_per_c: [{:.6g}, {:.6g}, {:.6g}]\n  gyro_b_dph_per_c: [{:.6g}, {:.6g}, {:.6g}]\n",
      samples_path, fa.temp_span, fb.temp_span, options.temp_ref, ka.x(), ka.y(), ka.z(), kb.x(), kb.y(), kb.z());
  if (fa.ok && fb.ok && !emit(yaml, output_path, json)) return 1;
  if (json) {
    std::printf("%s\n",
                fmt::format("{{\"a\": {{\"ok\": {}, \"span_c\": {:.4g}, \"k_dph_per_c\": [{:.6g}, {:.6g}, "
                            "{:.6g}]}}, \"b\": {{\"ok\": {}, \"span_c\": {:.4g}, \"k_dph_per_c\": [{:.6g}, "
                            "{:.6g}, {:.6g}]}}}}",
                            fa.ok, fa.temp_span, ka.x(), ka.y(), ka.z(), fb.ok, fb.temp_span, kb.x(), kb.y(), kb.z())
                    .c_str());
  }
  for (const auto& [name, f] : {std::pair{"A", &fa}, std::pair{"B", &fb}}) {
    if (!f->ok) std::fprintf(stderr, "twinspin-calibrate: IMU %s: fit refused: %s\n", name, f->reason);
  }
  return fa.ok && fb.ok ? 0 : 1;
}

int run(int argc, char** argv) {
  CLI::App app{
      "Calibration tables from recorded runs (samples files, DATA-FORMATS.md), written as estimator-config\n"
      "YAML for twinspin-replay --calibration or the daemon's estimator section.\n"
      "Exit codes: 0 fitted, 1 a fit was refused (reason printed), 2 bad arguments or bad input."};
  app.require_subcommand(1);
  std::string samples_path, output_path, config_path;
  EncoderCalibrationOptions eo;
  double from_s = 300.0;
  bool json = false;
  CLI::App* enc = app.add_subcommand(
      "encoders",
      "encoder harmonic error (MODEL.md §9, deg): vehicle still, both tables at a constant rate; fitted from the\n"
      "gyro on each table's axis (IMU A y, IMU B x)");
  CLI::App* temp = app.add_subcommand(
      "temperature",
      "gyro bias temperature coefficients (deg/h/degC): a run whose temperature changes; the estimator's bias\n"
      "estimates regressed on the IMU temperatures");
  for (CLI::App* sub : {enc, temp}) {
    sub->add_option("samples", samples_path, "the recorded run, *.samples.csv")->required()->check(CLI::ExistingFile);
    sub->add_option("-o,--output", output_path, "write the YAML to this file (default: standard output)");
    sub->add_flag("--json", json, "print the fit as one JSON object on stdout (the YAML then needs -o)");
  }
  enc->add_option("--harmonics", eo.harmonics, "harmonics per encoder, 1..8")
      ->check(CLI::Range(1, 8))
      ->capture_default_str();
  enc->add_option("--trend-degree", eo.trend_degree, "degree of the slow gyro trend (bias drift), 0..10")
      ->check(CLI::Range(0, 10))
      ->capture_default_str();
  temp->add_option("--config", config_path, "estimator YAML the run is replayed with")->check(CLI::ExistingFile);
  temp->add_option("--from", from_s, "use the bias estimates from this time on (filter converged), s")
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (enc->parsed()) return run_encoders(samples_path, output_path, eo, json);
  return run_temperature(samples_path, output_path, config_path, from_s, json);
}

}  // namespace

int main(int argc, char** argv) { return twinspin::guarded_main("twinspin-calibrate", run, argc, argv); }
