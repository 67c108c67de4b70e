// twinspin-replay: run the error filter (or the grid bank) and the attitude on a samples file.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "common/guarded_main.h"
#include "common/worker_pool.h"
#include "config/estimator_config.h"
#include "fusion/twin_estimator.h"
#include "sensors/csv/estimates_csv.h"
#include "sensors/csv/gnss_csv.h"
#include "sensors/csv/samples_csv.h"
#include "tools/lib/progress.h"

using namespace twinspin;

namespace {

int run(int argc, char** argv) {
  CLI::App app{
      "Replay a synchronised samples file (DATA-FORMATS.md) through the dual-IMU error filter\n"
      "(MODEL.md §5) and the attitude (§6); write an estimates row at the time stamp of every\n"
      "input row. The first seconds must be still (levelling with the given heading).\n"
      "Exit codes: 0 done, 1 failed while running, 2 bad arguments or bad input file."};
  std::string samples_path, estimates_path, config_path, calibration_path, gnss_path;
  std::optional<double> lat_deg, heading_deg, level_s, half_window_s;
  std::string rate_source, delta_column;
  int decimate = 1;
  std::optional<std::size_t> bank_size;
  std::size_t threads = 0;
  bool json = false;
  app.add_option("samples", samples_path, "input *.samples.csv")->required()->check(CLI::ExistingFile);
  app.add_option("-o,--output", estimates_path, "output *.estimates.csv")->required();
  app.add_option("--config", config_path, "estimator YAML (config/estimator.yaml); flags below override it")
      ->check(CLI::ExistingFile);
  app.add_option("--calibration", calibration_path,
                 "encoder tables from twinspin-calibrate (a config fragment, read after --config)")
      ->check(CLI::ExistingFile);
  app.add_option("--lat-deg", lat_deg, "site latitude, degrees (default 59.94)");
  app.add_option("--heading-deg", heading_deg, "initial heading, degrees from North towards East (default 0)");
  app.add_option("--level-s", level_s, "still time at the start averaged for levelling, s (default 10)");
  app.add_option("--smoothing-s", half_window_s, "half window of the readings inside F, s; 0 = raw (default 0.25)");
  app.add_option("--rate-source", rate_source, "body rate from: both_imus | thesis_imu_b (default both_imus)")
      ->check(CLI::IsMember({"both_imus", "thesis_imu_b"}));
  app.add_option("--delta-column", delta_column, "delta column of F: corrected | literal (default corrected)")
      ->check(CLI::IsMember({"corrected", "literal"}));
  app.add_option("--bank", bank_size,
                 "grid bank of M filters over theta (MODEL.md §7), 1..32; 1 = single EKF (default: config, else 1); "
                 "adds the columns weight_0 .. weight_<M-1>")
      ->check(CLI::Range(std::size_t{1}, kMaxBankSize));
  app.add_option("--gnss", gnss_path,
                 "GNSS fixes (*.gnss.csv, DATA-FORMATS.md) for the GNSS-aided mode (MODEL.md §8), fed in time "
                 "order with the samples")
      ->check(CLI::ExistingFile);
  app.add_option("--threads", threads,
                 "threads that step the bank's filters, 0.." + std::to_string(kMaxBankSize) +
                     "; 0 = one per core, at most M; the output does not depend on it. Faster with idle "
                     "cores; on a busy machine about as fast as 1 (the filters of a worker that is off its "
                     "core are taken over) (default 0)")
      ->check(CLI::Range(std::size_t{0}, kMaxBankSize));
  app.add_option("--decimate", decimate, "write every Nth row (default 1)")->check(CLI::PositiveNumber);
  app.add_flag("--json", json, "print the run summary as one JSON object on stdout");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }

  EstimatorOptions options;
  try {
    if (!config_path.empty()) options = config::load_estimator_config(config_path);
    if (!calibration_path.empty()) options = config::load_estimator_config(calibration_path, options);
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "twinspin-replay: %s\n", e.what());
    return 2;
  }
  if (lat_deg) options.latitude = *lat_deg * kDeg;
  if (heading_deg) options.initial_heading = *heading_deg * kDeg;
  if (level_s) options.level_duration = *level_s;
  if (half_window_s) options.smoothing_half_window = *half_window_s;
  if (!rate_source.empty())
    options.filter.rate_source = rate_source == "thesis_imu_b" ? RateSource::kThesisImuB : RateSource::kBothImus;
  if (!delta_column.empty())
    options.filter.delta_column = delta_column == "literal" ? DeltaColumn::kLiteral : DeltaColumn::kCorrected;
  if (bank_size) options.bank.size = *bank_size;
  try {
    validate(options.bank);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "twinspin-replay: %s\n", e.what());
    return 2;
  }
  // One weight column per filter of a bank; their theta are in the summary.
  std::vector<std::string> weight_columns;
  if (options.bank.size > 1)
    for (std::size_t j = 0; j < options.bank.size; ++j) weight_columns.push_back("weight_" + std::to_string(j));

  const auto wall0 = std::chrono::steady_clock::now();
  double t_first = 0.0, t_last = 0.0;
  std::uint64_t rows = 0, written = 0;
  TwinEstimator estimator(options);
  if (threads == 0) threads = std::max(1U, std::thread::hardware_concurrency());
  WorkerPool pool(std::min(threads, options.bank.size));
  estimator.set_bank_runner(&pool);
  try {
    csv::SamplesReader reader(samples_path);
    csv::EstimatesWriter writer(estimates_path, weight_columns);
    tools::Progress progress("replay", static_cast<double>(tools::count_lines_if_terminal(samples_path)));
    std::optional<csv::GnssReader> gnss;
    if (!gnss_path.empty()) gnss.emplace(gnss_path);
    GnssFix fix;
    bool fix_pending = gnss && gnss->next(fix);
    SyncedSample s;
    Estimate e;
    while (reader.next(s)) {
      if (rows == 0) t_first = s.t;
      t_last = s.t;
      // Every fix up to this sample's time goes in before the sample.
      for (; fix_pending && fix.t <= s.t; fix_pending = gnss->next(fix)) estimator.add_gnss(fix);
      const bool have = estimator.process(s, e);
      if (have && rows % static_cast<std::uint64_t>(decimate) == 0) {
        writer.write(e, std::span<const double>(e.bank_weights.data(), weight_columns.size()));
        ++written;
      }
      ++rows;
      if (rows % 4096 == 0) progress.update(static_cast<double>(rows));
    }
    progress.finish();
    writer.close();
  } catch (const csv::FormatError& e) {
    std::fprintf(stderr, "twinspin-replay: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "twinspin-replay: %s\n", e.what());
    return 1;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const EstimatorStats& st = estimator.stats();
  const double mean_nis = st.pseudo_updates > 0 ? st.nis_sum / static_cast<double>(st.pseudo_updates) : 0.0;
  const double span = t_last - t_first;
  const GridBank& bank = estimator.bank();
  const ThetaPosterior theta = bank.theta_estimate();
  if (json) {
    std::string grid;
    for (std::size_t j = 0; j < bank.size(); ++j)
      grid += fmt::format("{}{:.6g}", j > 0 ? ", " : "", bank.theta(j) / kDeg);
    std::printf(
        "%s\n",
        fmt::format(
            "{{\"rows\": {}, \"written\": {}, \"invalid_samples\": {}, \"filter_steps\": {}, "
            "\"mean_pseudo_nis\": {:.6g}, \"duration_s\": {:.6g}, \"wall_s\": {:.6g}, "
            "\"speed_x_realtime\": {:.6g}, \"bank_size\": {}, \"bank_threads\": {}, \"bank_theta_dps2_rthz\": [{}], "
            "\"theta_dps2_rthz\": {:.6g}, \"sigma_theta_dps2_rthz\": {:.6g}, "
            "\"bank_status\": \"{}\", \"bank_resets\": {}, \"gnss_fixes\": {}, "
            "\"gnss_used\": {}, \"gnss_rejected_gate\": {}, \"gnss_rejected_accuracy\": {}, "
            "\"gnss_dropped\": {}, \"gnss_aided_at_end\": {}}}",
            rows, written, st.invalid_samples, st.filter_steps, mean_nis, span, wall, wall > 0 ? span / wall : 0.0,
            bank.size(), pool.threads(), grid, theta.theta / kDeg, theta.sigma_theta / kDeg,
            bank_status_name(bank.status()), bank.resets(), st.gnss_fixes, st.gnss_used, st.gnss_rejected_gate,
            st.gnss_rejected_accuracy, st.gnss_dropped, estimator.gnss_status().aided)
            .c_str());
  } else {
    if (bank.size() > 1) {
      std::fprintf(stderr, "twinspin-replay: bank of %zu over [%.4g, %.4g] deg/s^2/sqrt(Hz): theta %.4g +- %.2g, %s\n",
                   bank.size(), bank.theta(0) / kDeg, bank.theta(bank.size() - 1) / kDeg, theta.theta / kDeg,
                   theta.sigma_theta / kDeg, std::string(bank_status_name(bank.status())).c_str());
    }
    std::fprintf(stderr,
                 "twinspin-replay: %llu rows (%.1f s of data), %llu invalid, %llu written to %s; mean NIS %.3f "
                 "(expected 1); %.2f s wall, %.0fx real time\n",
                 static_cast<unsigned long long>(rows), span, static_cast<unsigned long long>(st.invalid_samples),
                 static_cast<unsigned long long>(written), estimates_path.c_str(), mean_nis, wall,
                 wall > 0 ? span / wall : 0.0);
    if (!gnss_path.empty()) {
      std::fprintf(stderr,
                   "twinspin-replay: GNSS %llu fixes, %llu used, %llu rejected by the gate, %llu by their accuracy, "
                   "%llu dropped\n",
                   static_cast<unsigned long long>(st.gnss_fixes), static_cast<unsigned long long>(st.gnss_used),
                   static_cast<unsigned long long>(st.gnss_rejected_gate),
                   static_cast<unsigned long long>(st.gnss_rejected_accuracy),
                   static_cast<unsigned long long>(st.gnss_dropped));
    }
  }
  return rows == 0 ? 2 : 0;
}

}  // namespace

int main(int argc, char** argv) { return twinspin::guarded_main("twinspin-replay", run, argc, argv); }
