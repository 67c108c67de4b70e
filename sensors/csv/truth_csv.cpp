#include "sensors/csv/truth_csv.h"

#include <cmath>

namespace twinspin::csv {

namespace {

constexpr const char* kAxes[3] = {"x", "y", "z"};
constexpr const char* kEuler[3] = {"heading", "pitch", "roll"};
constexpr const char* kQuat[4] = {"q_w", "q_x", "q_y", "q_z"};
constexpr const char* kVel[3] = {"v_e", "v_n", "v_u"};

std::vector<std::string> truth_columns(bool with_velocity) {
  std::vector<std::string> c{"t", "heading", "pitch", "roll", "q_w", "q_x", "q_y", "q_z", "phi_a", "phi_b"};
  for (const char* axis : kAxes) c.push_back(std::string("bias_a_") + axis);
  for (const char* axis : kAxes) c.push_back(std::string("bias_b_") + axis);
  if (with_velocity)
    for (const char* v : kVel) c.emplace_back(v);
  return c;
}

}  // namespace

TruthReader::TruthReader(const std::string& path) : reader_(path, "t"), t_(reader_.require("t")) {
  for (std::size_t i = 0; i < 3; ++i) euler_[i] = reader_.require(kEuler[i]);
  for (std::size_t i = 0; i < 4; ++i) q_[i] = reader_.require(kQuat[i]);
  phi_a_ = reader_.require("phi_a");
  phi_b_ = reader_.require("phi_b");
  for (std::size_t i = 0; i < 3; ++i) bias_a_[i] = reader_.require(std::string("bias_a_") + kAxes[i]);
  for (std::size_t i = 0; i < 3; ++i) bias_b_[i] = reader_.require(std::string("bias_b_") + kAxes[i]);
  bool any_velocity = false;
  for (std::size_t i = 0; i < 3; ++i) {
    v_[i] = reader_.find(kVel[i]);
    any_velocity = any_velocity || v_[i].has_value();
  }
  if (any_velocity) {  // the velocity columns come as a set
    for (std::size_t i = 0; i < 3; ++i)
      if (!v_[i]) reader_.require(kVel[i]);
  }
}

bool TruthReader::next(TruthRow& row) {
  if (!reader_.next(row_)) return false;
  const Row& r = row_;
  row.t = reader_.number(r, t_);
  row.euler.heading = reader_.number(r, euler_[0]);
  row.euler.pitch = reader_.number(r, euler_[1]);
  row.euler.roll = reader_.number(r, euler_[2]);
  const double qw = reader_.number(r, q_[0]);
  const double qx = reader_.number(r, q_[1]);
  const double qy = reader_.number(r, q_[2]);
  const double qz = reader_.number(r, q_[3]);
  row.q_b_n = Quat(qw, qx, qy, qz);
  row.phi_a = reader_.number(r, phi_a_);
  row.phi_b = reader_.number(r, phi_b_);
  for (Eigen::Index i = 0; i < 3; ++i) {
    const auto k = static_cast<std::size_t>(i);
    row.bias_a[i] = reader_.number(r, bias_a_[k]);
    row.bias_b[i] = reader_.number(r, bias_b_[k]);
  }
  row.v_n.reset();
  if (v_[0]) {
    Vec3 v;
    int nans = 0;
    for (Eigen::Index i = 0; i < 3; ++i) {
      v[i] = reader_.number_or_nan(r, *v_[static_cast<std::size_t>(i)]);
      if (std::isnan(v[i])) ++nans;
    }
    if (nans == 0) {
      row.v_n = v;
    } else if (nans != 3) {
      reader_.fail(r.line(), "", "velocity v_e, v_n, v_u must be all numbers or all nan");
    }
  }
  return true;
}

TruthWriter::TruthWriter(const std::string& path, bool with_velocity)
    : writer_(path, truth_columns(with_velocity),
              {"twinspin truth (DATA-FORMATS.md); SI units: s, rad, rad/s, m/s; q_* = true q_b_n (Hamilton)"}),
      with_velocity_(with_velocity) {}

void TruthWriter::write(const TruthRow& row) {
  writer_.time(row.t);
  writer_.number(row.euler.heading);
  writer_.number(row.euler.pitch);
  writer_.number(row.euler.roll);
  writer_.number(row.q_b_n.w());
  writer_.number(row.q_b_n.x());
  writer_.number(row.q_b_n.y());
  writer_.number(row.q_b_n.z());
  writer_.number(row.phi_a);
  writer_.number(row.phi_b);
  for (Eigen::Index i = 0; i < 3; ++i) writer_.number(row.bias_a[i]);
  for (Eigen::Index i = 0; i < 3; ++i) writer_.number(row.bias_b[i]);
  if (with_velocity_) {
    for (Eigen::Index i = 0; i < 3; ++i) writer_.number(row.v_n ? (*row.v_n)[i] : std::nan(""));
  }
  writer_.end_row();
}

std::vector<TruthRow> read_all_truth(const std::string& path) {
  TruthReader reader(path);
  std::vector<TruthRow> out;
  TruthRow r;
  while (reader.next(r)) out.push_back(r);
  return out;
}

void write_all_truth(const std::string& path, const std::vector<TruthRow>& rows, bool with_velocity) {
  TruthWriter writer(path, with_velocity);
  for (const auto& r : rows) writer.write(r);
  writer.close();
}

}  // namespace twinspin::csv
