// Estimates against truth: the error statistics that twinspin-eval prints and the
// benchmarks reuse. Pure in-memory computation; reading files is the caller's business.
//
// Errors are estimate − truth. Units (what people read): attitude in degrees, every
// angle difference wrapped to (−180°, 180°]; gyro biases eps_* in °/h; the C_A, C_B
// entries in ppm; delta in arcmin. "rms" is over the matched rows with t >= from_s;
// "final" is the last such row. Sigmas are the estimator's reported 1-sigma there.
#pragma once

#include <cstddef>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "fusion/estimate.h"
#include "sensors/truth_types.h"

namespace twinspin::tools {

struct EvalOptions {
  double from_s = -std::numeric_limits<double>::infinity();  // start of the RMS window, s
  double match_tolerance_s = 1e-9;                           // an estimate and a truth row match when |dt| <= this
};

/// Statistics of one quantity, in the unit of the group it sits in.
struct ErrorStat {
  std::string name;  // "heading", "eps_a_x", "ca_11", "delta", ...
  double rms = std::numeric_limits<double>::quiet_NaN();
  double final_err = std::numeric_limits<double>::quiet_NaN();
  double final_sigma = std::numeric_limits<double>::quiet_NaN();
};

struct ErrorTable {
  double from_s = 0.0;
  std::size_t estimate_rows = 0;                              // estimates rows seen
  std::size_t matched_rows = 0;                               // estimates rows with a truth row at the same t
  std::size_t unmatched_rows = 0;                             // estimates rows skipped for want of a truth row
  std::size_t window_rows = 0;                                // matched rows with t >= from_s (the RMS window)
  double t_first = std::numeric_limits<double>::quiet_NaN();  // first and last t in the window
  double t_final = std::numeric_limits<double>::quiet_NaN();

  std::vector<ErrorStat> attitude_deg;  // heading, pitch, roll
  std::vector<ErrorStat> bias_dph;      // eps_a_x, eps_a_y, eps_a_z, eps_b_x, eps_b_y, eps_b_z
  bool has_constants = false;           // the rest only with truth constants
  std::vector<ErrorStat> c_ppm;         // ca_11 ... cb_33 in state::names() order (column-stacked)
  std::optional<ErrorStat> delta_arcmin;
};

/// Accumulates matched (estimate, truth) pairs; for streaming over large files.
class ErrorAccumulator {
 public:
  explicit ErrorAccumulator(std::optional<TruthConstants> constants = std::nullopt, EvalOptions options = {});
  /// One estimate and the truth row at the same time.
  void add_match(const Estimate& estimate, const TruthRow& truth);
  /// One estimate row that had no truth row.
  void add_unmatched() { ++unmatched_; }
  ErrorTable result() const;

 private:
  struct Sum {
    double sum_sq = 0.0;
    double final_err = std::numeric_limits<double>::quiet_NaN();
    double final_sigma = std::numeric_limits<double>::quiet_NaN();
    void add(double err, double sigma) {
      sum_sq += err * err;
      final_err = err;
      final_sigma = sigma;
    }
  };

  std::optional<TruthConstants> constants_;
  EvalOptions options_;
  std::size_t matched_ = 0, unmatched_ = 0, window_ = 0;
  double t_first_ = std::numeric_limits<double>::quiet_NaN();
  double t_final_ = std::numeric_limits<double>::quiet_NaN();
  Sum attitude_[3];
  Sum bias_[6];
  Sum c_[18];
  Sum delta_;
};

/// Joins estimates and truth on t (both sorted by strictly increasing t, as the readers
/// guarantee; std::invalid_argument otherwise) and computes the table. Estimates may be
/// decimated: each is matched to the truth row with the same t.
ErrorTable compute_errors(std::span<const Estimate> estimates, std::span<const TruthRow> truth,
                          const std::optional<TruthConstants>& constants = std::nullopt,
                          const EvalOptions& options = {});

/// The table for people (fixed-width text, several lines).
std::string format_error_table(const ErrorTable& table);
/// One JSON object with the same numbers; keys "<name>_<rms|final_err|final_sigma>_<unit>"
/// (e.g. "heading_final_err_deg", "eps_a_x_rms_dph", "ca_11_final_sigma_ppm"); NaN as null.
std::string format_error_json(const ErrorTable& table);

}  // namespace twinspin::tools
