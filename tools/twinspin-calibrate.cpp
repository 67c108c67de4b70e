// twinspin-calibrate: encoder calibration (MODEL.md §9) from a recorded calibration run.
//
//   twinspin-calibrate SAMPLES.csv [-o encoders.yaml] [--harmonics K] [--trend-degree D] [--json]
//
// The run: vehicle still, both tables turning at a constant rate for a few minutes. Fits
// the harmonic error of each encoder from the gyro on its table's axis (encoder_calibration.h)
// and writes the tables as an estimator-config fragment (`encoders: a: [[k, a_deg, b_deg], ...]`)
// that twinspin-replay --calibration reads.
// Exit codes: 0 both fitted; 1 a fit was refused (the reason is printed); 2 bad arguments
// or a bad input file (file, line, column).
#include <cstdio>
#include <fstream>
#include <string>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "fusion/encoder_calibration.h"
#include "fusion/error_filter_options.h"
#include "sensors/csv/samples_csv.h"
#include "tools/lib/guarded_main.h"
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

int run(int argc, char** argv) {
  CLI::App app{
      "Encoder calibration (MODEL.md §9) from a samples file (DATA-FORMATS.md) recorded with the vehicle\n"
      "still and both tables turning at a constant rate: fits the harmonic error of each encoder (deg) from\n"
      "the gyro on its table's axis (IMU A y, IMU B x) and writes the correction tables as YAML.\n"
      "Exit codes: 0 both fitted, 1 a fit was refused (reason printed), 2 bad arguments or bad input."};
  std::string samples_path, output_path;
  EncoderCalibrationOptions o;
  bool json = false;
  app.add_option("samples", samples_path, "the calibration run, *.samples.csv")->required()->check(CLI::ExistingFile);
  app.add_option("-o,--output", output_path, "write the tables to this YAML file (default: standard output)");
  app.add_option("--harmonics", o.harmonics, "harmonics per encoder, 1..8")
      ->check(CLI::Range(1, 8))
      ->capture_default_str();
  app.add_option("--trend-degree", o.trend_degree, "degree of the slow gyro trend (bias drift), 0..10")
      ->check(CLI::Range(0, 10))
      ->capture_default_str();
  app.add_flag("--json", json, "print the fit as one JSON object on stdout (the YAML then needs -o)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }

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
  if (ra.ok && rb.ok) {
    if (output_path.empty()) {
      if (!json) std::fputs(yaml.c_str(), stdout);
    } else {
      std::ofstream out(output_path);
      out << yaml;
      if (!out) {
        std::fprintf(stderr, "twinspin-calibrate: cannot write %s\n", output_path.c_str());
        return 1;
      }
    }
  }
  if (json) std::printf("{%s, %s}\n", json_result("a", ra).c_str(), json_result("b", rb).c_str());
  for (const auto& [name, r] : {std::pair{"A", &ra}, std::pair{"B", &rb}}) {
    if (!r->ok) std::fprintf(stderr, "twinspin-calibrate: encoder %s: fit refused: %s\n", name, r->reason);
  }
  return ra.ok && rb.ok ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) { return twinspin::tools::guarded_main("twinspin-calibrate", run, argc, argv); }
