#include "sensors/csv/estimates_csv.h"

#include <array>
#include <stdexcept>

namespace twinspin::csv {

namespace {

// Offsets into estimates_columns().
constexpr std::size_t kT = 0;
constexpr std::size_t kEuler = 1;       // heading, pitch, roll
constexpr std::size_t kSigmaEuler = 4;  // sigma_heading, ...
constexpr std::size_t kQuat = 7;        // q_w, q_x, q_y, q_z
constexpr std::size_t kStates = 11;
constexpr std::size_t kSigmas = kStates + state::kN;
constexpr std::size_t kTheta = kSigmas + state::kN;
constexpr std::size_t kSigmaTheta = kTheta + 1;
constexpr std::size_t kMode = kSigmaTheta + 1;
constexpr std::size_t kNColumns = kMode + 1;

constexpr std::array<Mode, 3> kModes = {Mode::kAlignment, Mode::kAutonomous, Mode::kGnssAided};

}  // namespace

const std::vector<std::string>& estimates_columns() {
  static const std::vector<std::string> columns = [] {
    std::vector<std::string> c{"t",   "heading", "pitch", "roll", "sigma_heading", "sigma_pitch", "sigma_roll",
                               "q_w", "q_x",     "q_y",   "q_z"};
    for (const auto name : state::names()) c.emplace_back(name);
    for (const auto name : state::names()) c.push_back("sigma_" + std::string(name));
    c.emplace_back("theta");
    c.emplace_back("sigma_theta");
    c.emplace_back("mode");
    return c;
  }();
  return columns;
}

std::optional<Mode> parse_mode(std::string_view text) {
  for (const Mode m : kModes)
    if (mode_name(m) == text) return m;
  return std::nullopt;
}

// ---- writer ----------------------------------------------------------------------------

namespace {
std::vector<std::string> with_extra(std::vector<std::string> extra) {
  std::vector<std::string> c = estimates_columns();
  for (auto& e : extra) {
    for (const auto& existing : c)
      if (existing == e) throw std::invalid_argument("estimates: extra column duplicates '" + e + "'");
    c.push_back(std::move(e));
  }
  return c;
}
}  // namespace

EstimatesWriter::EstimatesWriter(const std::string& path, const std::vector<std::string>& extra_columns)
    : writer_(path, with_extra(extra_columns),
              {"twinspin estimates (DATA-FORMATS.md); SI units: s, rad, rad/s, theta rad/s^2/sqrt(Hz); "
               "sigma_* = 1-sigma"}),
      n_extra_(extra_columns.size()) {}

void EstimatesWriter::write(const Estimate& e, std::span<const double> extra) {
  if (extra.size() != n_extra_) {
    throw std::invalid_argument("estimates: " + std::to_string(extra.size()) + " extra values for " +
                                std::to_string(n_extra_) + " extra columns");
  }
  writer_.time(e.t);
  writer_.number(e.euler.heading);
  writer_.number(e.euler.pitch);
  writer_.number(e.euler.roll);
  writer_.number(e.sigma_euler.heading);
  writer_.number(e.sigma_euler.pitch);
  writer_.number(e.sigma_euler.roll);
  writer_.number(e.q_b_n.w());
  writer_.number(e.q_b_n.x());
  writer_.number(e.q_b_n.y());
  writer_.number(e.q_b_n.z());
  for (Eigen::Index i = 0; i < state::kN; ++i) writer_.number(e.x[i]);
  for (Eigen::Index i = 0; i < state::kN; ++i) writer_.number(e.sigma[i]);
  writer_.number(e.theta);
  writer_.number(e.sigma_theta);
  writer_.text(mode_name(e.mode));
  for (const double v : extra) writer_.number(v);
  writer_.end_row();
}

// ---- reader ----------------------------------------------------------------------------

EstimatesReader::EstimatesReader(const std::string& path, const std::vector<std::string>& extra_columns)
    : reader_(path, "t") {
  const auto& names = estimates_columns();
  index_.reserve(kNColumns);
  for (const auto& n : names) index_.push_back(reader_.require(n));
  for (const auto& n : extra_columns) extra_index_.push_back(reader_.require(n));
  extra_values_.resize(extra_index_.size());
}

bool EstimatesReader::next(Estimate& e) {
  if (!reader_.next(row_)) return false;
  const Row& r = row_;
  auto num = [&](std::size_t k) { return reader_.number_or_nan(r, index_[k]); };
  e.t = reader_.number(r, index_[kT]);
  e.euler.heading = num(kEuler);
  e.euler.pitch = num(kEuler + 1);
  e.euler.roll = num(kEuler + 2);
  e.sigma_euler.heading = num(kSigmaEuler);
  e.sigma_euler.pitch = num(kSigmaEuler + 1);
  e.sigma_euler.roll = num(kSigmaEuler + 2);
  const double qw = num(kQuat), qx = num(kQuat + 1), qy = num(kQuat + 2), qz = num(kQuat + 3);
  e.q_b_n = Quat(qw, qx, qy, qz);
  for (Eigen::Index i = 0; i < state::kN; ++i) {
    e.x[i] = num(kStates + static_cast<std::size_t>(i));
  }
  for (Eigen::Index i = 0; i < state::kN; ++i) {
    e.sigma[i] = num(kSigmas + static_cast<std::size_t>(i));
  }
  e.theta = num(kTheta);
  e.sigma_theta = num(kSigmaTheta);
  const std::string_view mode_text = r.field(index_[kMode]);
  const auto mode = parse_mode(mode_text);
  if (!mode) {
    reader_.fail(r, index_[kMode],
                 "unknown mode \"" + std::string(mode_text) + "\" (expected alignment, autonomous or gnss_aided)");
  }
  e.mode = *mode;
  for (std::size_t i = 0; i < extra_index_.size(); ++i) extra_values_[i] = reader_.number_or_nan(r, extra_index_[i]);
  return true;
}

std::vector<Estimate> read_all_estimates(const std::string& path) {
  EstimatesReader reader(path);
  std::vector<Estimate> out;
  Estimate e;
  while (reader.next(e)) out.push_back(e);
  return out;
}

}  // namespace twinspin::csv
