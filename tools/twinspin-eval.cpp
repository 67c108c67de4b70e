// twinspin-eval: compare an estimates file with the truth of a simulation.
//
//   twinspin-eval ESTIMATES.csv TRUTH.csv [--truth-yaml FILE] [--from SECONDS] [--json]
//
// Exit codes: 0 ok; 2 bad usage or a bad input file (the message names file, line and
// column); 1 when no estimates row matched a truth row (in the --from window).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "common/guarded_main.h"
#include "sensors/csv/csv_table.h"
#include "sensors/csv/estimates_csv.h"
#include "sensors/csv/truth_csv.h"
#include "sensors/csv/truth_yaml.h"
#include "tools/lib/evaluation.h"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitNoMatch = 1;
constexpr int kExitBadInput = 2;

/// Streams both files, joining each estimates row to the truth row with the same t.
twinspin::tools::ErrorTable evaluate(const std::string& estimates_path, const std::string& truth_path,
                                     const std::optional<twinspin::TruthConstants>& constants,
                                     const twinspin::tools::EvalOptions& options) {
  twinspin::csv::EstimatesReader estimates(estimates_path);
  twinspin::csv::TruthReader truth(truth_path);
  twinspin::tools::ErrorAccumulator acc(constants, options);
  twinspin::Estimate e;
  twinspin::TruthRow tr;
  bool have_truth = truth.next(tr);
  while (estimates.next(e)) {
    while (have_truth && tr.t < e.t - options.match_tolerance_s) have_truth = truth.next(tr);
    if (have_truth && std::abs(tr.t - e.t) <= options.match_tolerance_s) {
      acc.add_match(e, tr);
    } else {
      acc.add_unmatched();
    }
  }
  while (have_truth) have_truth = truth.next(tr);  // check the rest of the file too
  return acc.result();
}

int run(int argc, char** argv) {
  CLI::App app{
      "Compare a twinspin estimates file with the truth of a simulation.\n"
      "Rows are joined on t (the same time within 1e-9 s; estimates may be decimated;\n"
      "estimates rows without a truth row are skipped and counted). Errors are\n"
      "estimate - truth. Units: attitude heading/pitch/roll in degrees (wrapped to\n"
      "+-180 deg), gyro biases eps_a_*/eps_b_* in deg/h, C_A/C_B entries ca_*/cb_* in ppm,\n"
      "delta in arcmin; --from in seconds of the files' time t. RMS is over t >= --from,\n"
      "'final' is the last matched row there, 'sigma' the estimator's 1-sigma.\n"
      "Exit codes: 0 ok, 1 no row matched, 2 bad usage or bad input file.",
      "twinspin-eval"};
  std::string estimates_path, truth_path, yaml_path;
  double from_s = 0.0;
  bool json = false;
  app.add_option("ESTIMATES", estimates_path, "estimates file (*.estimates.csv)")->required();
  app.add_option("TRUTH", truth_path, "truth file (*.truth.csv)")->required();
  app.add_option("--truth-yaml", yaml_path, "truth constants (*.truth.yaml): adds C_A, C_B (ppm) and delta (arcmin)");
  CLI::Option* from_opt =
      app.add_option("--from", from_s, "start of the RMS window, in seconds of t (default: all rows)");
  app.add_flag("--json", json, "print one JSON object instead of the table");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kExitOk : kExitBadInput;
  }

  twinspin::tools::EvalOptions options;
  if (*from_opt) {
    if (!std::isfinite(from_s)) {
      std::fprintf(stderr, "twinspin-eval: --from must be a finite number of seconds\n");
      return kExitBadInput;
    }
    options.from_s = from_s;
  }

  twinspin::tools::ErrorTable table;
  try {
    std::optional<twinspin::TruthConstants> constants;
    if (!yaml_path.empty()) constants = twinspin::csv::read_truth_yaml(yaml_path);
    table = evaluate(estimates_path, truth_path, constants, options);
  } catch (const twinspin::csv::FormatError& e) {
    std::fprintf(stderr, "twinspin-eval: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "twinspin-eval: %s\n", e.what());
    return kExitBadInput;
  }

  if (json) {
    std::fputs(twinspin::tools::format_error_json(table).c_str(), stdout);
  } else {
    std::printf("estimates: %s\ntruth:     %s\n", estimates_path.c_str(), truth_path.c_str());
    if (!yaml_path.empty()) std::printf("constants: %s\n", yaml_path.c_str());
    std::fputs(twinspin::tools::format_error_table(table).c_str(), stdout);
  }
  if (table.window_rows == 0) {
    std::fprintf(stderr, "twinspin-eval: no estimates row matched a truth row%s (%zu estimates rows)\n",
                 std::isfinite(options.from_s) ? " at t >= --from" : "", table.estimate_rows);
    return kExitNoMatch;
  }
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) { return twinspin::guarded_main("twinspin-eval", run, argc, argv); }
