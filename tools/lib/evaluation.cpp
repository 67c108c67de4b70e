#include "tools/lib/evaluation.h"

#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <utility>

#include "fusion/frames.h"
#include "fusion/state_layout.h"
#include "fusion/units.h"

namespace twinspin::tools {

namespace {

constexpr double kPpm = 1e6;

constexpr std::array<const char*, 3> kAttitudeNames = {"heading", "pitch", "roll"};

/// State indices of the 18 C entries, in state::names() order.
int c_state(std::size_t i) { return i < 9 ? state::kCA + static_cast<int>(i) : state::kCB + static_cast<int>(i - 9); }

/// State indices of the six biases eps_a_x ... eps_b_z.
int bias_state(std::size_t i) {
  return i < 3 ? state::kEpsA + static_cast<int>(i) : state::kEpsB + static_cast<int>(i - 3);
}

/// Truth C(r, c) for state index s of a column-stacked block.
double c_truth(const TruthConstants& k, std::size_t i) {
  const Mat3& m = i < 9 ? k.C_a : k.C_b;
  const auto j = static_cast<Eigen::Index>(i % 9);
  return m(j % 3, j / 3);  // column-stacked: j = 3 * col + row
}

}  // namespace

ErrorAccumulator::ErrorAccumulator(std::optional<TruthConstants> constants, EvalOptions options)
    : constants_(std::move(constants)), options_(options) {}

void ErrorAccumulator::add_match(const Estimate& e, const TruthRow& truth) {
  ++matched_;
  if (!(e.t >= options_.from_s)) return;
  ++window_;
  if (window_ == 1) t_first_ = e.t;
  t_final_ = e.t;

  attitude_[0].add(wrap_pi(e.euler.heading - truth.euler.heading) / kDeg, e.sigma_euler.heading / kDeg);
  attitude_[1].add(wrap_pi(e.euler.pitch - truth.euler.pitch) / kDeg, e.sigma_euler.pitch / kDeg);
  attitude_[2].add(wrap_pi(e.euler.roll - truth.euler.roll) / kDeg, e.sigma_euler.roll / kDeg);
  for (std::size_t i = 0; i < 6; ++i) {
    const int s = bias_state(i);
    const auto axis = static_cast<Eigen::Index>(i % 3);
    const double truth_bias = i < 3 ? truth.bias_a[axis] : truth.bias_b[axis];
    bias_[i].add((e.x[s] - truth_bias) / kDph, e.sigma[s] / kDph);
  }
  if (constants_) {
    for (std::size_t i = 0; i < 18; ++i) {
      const int s = c_state(i);
      c_[i].add(kPpm * (e.x[s] - c_truth(*constants_, i)), kPpm * e.sigma[s]);
    }
    delta_.add((e.x[state::kDelta] - constants_->delta) / kArcmin, e.sigma[state::kDelta] / kArcmin);
  }
}

ErrorTable ErrorAccumulator::result() const {
  ErrorTable t;
  t.from_s = options_.from_s;
  t.estimate_rows = matched_ + unmatched_;
  t.matched_rows = matched_;
  t.unmatched_rows = unmatched_;
  t.window_rows = window_;
  t.t_first = t_first_;
  t.t_final = t_final_;
  const auto n = static_cast<double>(window_);
  auto stat = [n](std::string name, const Sum& s) {
    ErrorStat out;
    out.name = std::move(name);
    if (n > 0) out.rms = std::sqrt(s.sum_sq / n);
    out.final_err = s.final_err;
    out.final_sigma = s.final_sigma;
    return out;
  };
  for (std::size_t i = 0; i < 3; ++i) t.attitude_deg.push_back(stat(kAttitudeNames[i], attitude_[i]));
  for (std::size_t i = 0; i < 6; ++i)
    t.bias_dph.push_back(stat(std::string(state::names()[static_cast<std::size_t>(bias_state(i))]), bias_[i]));
  if (constants_) {
    t.has_constants = true;
    for (std::size_t i = 0; i < 18; ++i)
      t.c_ppm.push_back(stat(std::string(state::names()[static_cast<std::size_t>(c_state(i))]), c_[i]));
    t.delta_arcmin = stat("delta", delta_);
  }
  return t;
}

ErrorTable compute_errors(std::span<const Estimate> estimates, std::span<const TruthRow> truth,
                          const std::optional<TruthConstants>& constants, const EvalOptions& options) {
  for (std::size_t i = 1; i < estimates.size(); ++i) {
    if (!(estimates[i].t > estimates[i - 1].t))
      throw std::invalid_argument("compute_errors: estimates not sorted by strictly increasing t");
  }
  for (std::size_t i = 1; i < truth.size(); ++i) {
    if (!(truth[i].t > truth[i - 1].t))
      throw std::invalid_argument("compute_errors: truth not sorted by strictly increasing t");
  }

  ErrorAccumulator acc(constants, options);
  std::size_t j = 0;
  for (const Estimate& e : estimates) {
    while (j < truth.size() && truth[j].t < e.t - options.match_tolerance_s) ++j;
    if (j < truth.size() && std::abs(truth[j].t - e.t) <= options.match_tolerance_s) {
      acc.add_match(e, truth[j]);
    } else {
      acc.add_unmatched();
    }
  }
  return acc.result();
}

// ---- output ----------------------------------------------------------------------------

namespace {

std::string fixed(double v, const char* fmt = "%12.4f") {
  if (std::isnan(v)) return "           -";
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

void table_group(std::string& out, const std::vector<ErrorStat>& stats, const char* unit) {
  for (const auto& s : stats) {
    char name[32];
    std::snprintf(name, sizeof name, "%-10s", s.name.c_str());
    out += "  ";
    out += name;
    out += fixed(s.final_err);
    out += fixed(s.rms);
    out += fixed(s.final_sigma);
    out += "  ";
    out += unit;
    out += '\n';
  }
}

std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

void json_group(std::string& out, const std::vector<ErrorStat>& stats, const char* unit) {
  for (const auto& s : stats) {
    for (const auto& [what, v] :
         {std::pair<const char*, double>{"rms", s.rms}, {"final_err", s.final_err}, {"final_sigma", s.final_sigma}}) {
      out += ",\n  \"";
      out += s.name;
      out += '_';
      out += what;
      out += '_';
      out += unit;
      out += "\": ";
      out += json_number(v);
    }
  }
}

}  // namespace

std::string format_error_table(const ErrorTable& t) {
  std::string out;
  char line[256];
  std::snprintf(line, sizeof line,
                "estimates rows: %zu, matched with truth: %zu, skipped (no truth row at that t): %zu\n",
                t.estimate_rows, t.matched_rows, t.unmatched_rows);
  out += line;
  if (std::isfinite(t.from_s)) {
    std::snprintf(line, sizeof line, "window t >= %.6g s: %zu rows", t.from_s, t.window_rows);
  } else {
    std::snprintf(line, sizeof line, "window: all %zu matched rows", t.window_rows);
  }
  out += line;
  if (t.window_rows > 0) {
    std::snprintf(line, sizeof line, ", t = %.6g ... %.6g s", t.t_first, t.t_final);
    out += line;
  }
  out += "\n\n  quantity      final_err         rms  final_sigma  unit\n";
  table_group(out, t.attitude_deg, "deg");
  table_group(out, t.bias_dph, "deg/h");
  if (t.has_constants) {
    table_group(out, t.c_ppm, "ppm");
    if (t.delta_arcmin) table_group(out, {*t.delta_arcmin}, "arcmin");
  }
  out += "\n  (error = estimate - truth; rms over the window; final = last row of the window)\n";
  return out;
}

std::string format_error_json(const ErrorTable& t) {
  std::string out = "{\n";
  out += "  \"estimate_rows\": " + std::to_string(t.estimate_rows);
  out += ",\n  \"matched_rows\": " + std::to_string(t.matched_rows);
  out += ",\n  \"unmatched_rows\": " + std::to_string(t.unmatched_rows);
  out += ",\n  \"window_rows\": " + std::to_string(t.window_rows);
  out += ",\n  \"from_s\": " + json_number(t.from_s);
  out += ",\n  \"t_first_s\": " + json_number(t.t_first);
  out += ",\n  \"t_final_s\": " + json_number(t.t_final);
  json_group(out, t.attitude_deg, "deg");
  json_group(out, t.bias_dph, "dph");
  if (t.has_constants) {
    json_group(out, t.c_ppm, "ppm");
    if (t.delta_arcmin) json_group(out, {*t.delta_arcmin}, "arcmin");
  }
  out += "\n}\n";
  return out;
}

}  // namespace twinspin::tools
