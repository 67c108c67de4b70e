#include "sensors/csv/truth_yaml.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <utility>

#include <yaml-cpp/yaml.h>

namespace twinspin::csv {

namespace {

constexpr const char* kAxes[3] = {"x", "y", "z"};

std::string matrix_key(const char* prefix, int row, int col) {
  return std::string(prefix) + "_" + std::to_string(row + 1) + std::to_string(col + 1);
}

/// A number YAML 1.1 readers (e.g. PyYAML) also take for a float: always with a '.'.
std::string yaml_number(const std::string& key, double v) {
  if (!std::isfinite(v)) throw std::invalid_argument("truth yaml: " + key + " is not finite");
  std::string s = format_double(v);
  const std::size_t e = s.find('e');
  if (s.find('.') == std::string::npos) s.insert(e == std::string::npos ? s.size() : e, ".0");
  return s;
}

std::size_t line_of(const YAML::Node& node) {
  const YAML::Mark m = node.Mark();
  return m.line >= 0 ? static_cast<std::size_t>(m.line) + 1 : 0;
}

double get(const std::string& path, const YAML::Node& map, const std::string& key, const std::string& label) {
  const YAML::Node node = map[key];
  if (!node) throw YamlError(path, line_of(map), label, "missing key");
  if (!node.IsScalar()) throw YamlError(path, line_of(node), label, "not a number");
  std::string why;
  if (const auto v = parse_double(node.Scalar(), false, &why)) return *v;
  throw YamlError(path, line_of(node), label, why + ": \"" + node.Scalar() + "\"");
}

}  // namespace

void write_truth_yaml(const std::string& path, const TruthConstants& c) {
  std::string out;
  out += "# twinspin truth constants (DATA-FORMATS.md, *.truth.yaml), SI units.\n";
  out += "# ca_RC, cb_RC: C_A, C_B at row R, column C (1-based), filter meaning C = E - M^-1 (dimensionless)\n";
  out += "# delta: rad; acc_bias_*: m/s^2; theta: rad/s^2/sqrt(Hz) (gyro bias random-walk intensity)\n";
  out += "# forward: fa_RC, fb_RC: forward matrices M = (E + dK) C_p_s of IMU A, B (dimensionless)\n";
  auto put = [&out](const std::string& key, double v, const char* indent = "") {
    out += indent;
    out += key;
    out += ": ";
    out += yaml_number(key, v);
    out += '\n';
  };
  for (int r = 0; r < 3; ++r)
    for (int col = 0; col < 3; ++col) put(matrix_key("ca", r, col), c.C_a(r, col));
  for (int r = 0; r < 3; ++r)
    for (int col = 0; col < 3; ++col) put(matrix_key("cb", r, col), c.C_b(r, col));
  put("delta", c.delta);
  for (Eigen::Index i = 0; i < 3; ++i) put(std::string("acc_bias_a_") + kAxes[i], c.acc_bias_a[i]);
  for (Eigen::Index i = 0; i < 3; ++i) put(std::string("acc_bias_b_") + kAxes[i], c.acc_bias_b[i]);
  put("theta", c.theta);
  if (c.gs_a || c.gs_b) {
    out +=
        "# gs_a_RC, gs_b_RC: gyro g-sensitivity G_A, G_B (MODEL.md §11), row R = gyro axis, column C = specific-force "
        "axis, rad/s per m/s^2\n";
  }
  for (auto [prefix, m] : {std::pair<const char*, const std::optional<Mat3>*>{"gs_a", &c.gs_a}, {"gs_b", &c.gs_b}}) {
    if (!*m) continue;
    for (int r = 0; r < 3; ++r)
      for (int col = 0; col < 3; ++col) put(matrix_key(prefix, r, col), (**m)(r, col));
  }
  if (c.tau_b) {
    out +=
        "# tau_b: time offset of IMU B at t = 0, s (positive: its data later than its stamp); tau_b_drift: its rate, "
        "s/s\n";
    put("tau_b", *c.tau_b);
    put("tau_b_drift", c.tau_b_drift);
  }
  out += "forward:\n";
  for (int r = 0; r < 3; ++r)
    for (int col = 0; col < 3; ++col) put(matrix_key("fa", r, col), c.forward_a(r, col), "  ");
  for (int r = 0; r < 3; ++r)
    for (int col = 0; col < 3; ++col) put(matrix_key("fb", r, col), c.forward_b(r, col), "  ");

  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) throw YamlError(path, 0, "", std::string("cannot open for writing: ") + std::strerror(errno));
  const bool ok = std::fwrite(out.data(), 1, out.size(), f) == out.size();
  if (std::fclose(f) != 0 || !ok) throw YamlError(path, 0, "", std::string("write error: ") + std::strerror(errno));
}

TruthConstants read_truth_yaml(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw YamlError(path, 0, "", std::string("cannot open: ") + std::strerror(errno));
  } catch (const YAML::Exception& e) {
    throw YamlError(path, e.mark.line >= 0 ? static_cast<std::size_t>(e.mark.line) + 1 : 0, "", e.msg);
  }
  if (!root.IsMap()) throw YamlError(path, line_of(root), "", "expected a map of truth constants");
  const YAML::Node& map = root;

  TruthConstants c;
  // Keys are taken in the order the writer puts them, so the first fault is reported.
  for (auto [prefix, m] : {std::pair<const char*, Mat3*>{"ca", &c.C_a}, {"cb", &c.C_b}}) {
    for (int r = 0; r < 3; ++r) {
      for (int col = 0; col < 3; ++col) {
        const std::string key = matrix_key(prefix, r, col);
        (*m)(r, col) = get(path, map, key, key);
      }
    }
  }
  c.delta = get(path, map, "delta", "delta");
  for (auto [prefix, v] :
       {std::pair<const char*, Vec3*>{"acc_bias_a_", &c.acc_bias_a}, {"acc_bias_b_", &c.acc_bias_b}}) {
    for (Eigen::Index i = 0; i < 3; ++i) {
      const std::string key = std::string(prefix) + kAxes[i];
      (*v)[i] = get(path, map, key, key);
    }
  }
  c.theta = get(path, map, "theta", "theta");
  // Optional: the MODEL.md §11 errors; a matrix is all nine entries or none.
  for (auto [prefix, m] : {std::pair<const char*, std::optional<Mat3>*>{"gs_a", &c.gs_a}, {"gs_b", &c.gs_b}}) {
    bool any = false;
    for (int r = 0; r < 3; ++r)
      for (int col = 0; col < 3; ++col) any = any || static_cast<bool>(map[matrix_key(prefix, r, col)]);
    if (!any) continue;
    Mat3 g;
    for (int r = 0; r < 3; ++r) {
      for (int col = 0; col < 3; ++col) {
        const std::string key = matrix_key(prefix, r, col);
        g(r, col) = get(path, map, key, key);
      }
    }
    *m = g;
  }
  if (map["tau_b"] || map["tau_b_drift"]) {
    c.tau_b = get(path, map, "tau_b", "tau_b");
    if (map["tau_b_drift"]) c.tau_b_drift = get(path, map, "tau_b_drift", "tau_b_drift");
  }

  const YAML::Node forward = map["forward"];
  if (forward) {
    if (!forward.IsMap()) throw YamlError(path, line_of(forward), "forward", "expected a map");
    for (auto [prefix, m] : {std::pair<const char*, Mat3*>{"fa", &c.forward_a}, {"fb", &c.forward_b}}) {
      for (int r = 0; r < 3; ++r) {
        for (int col = 0; col < 3; ++col) {
          const std::string key = matrix_key(prefix, r, col);
          (*m)(r, col) = get(path, forward, key, "forward." + key);
        }
      }
    }
  }
  return c;
}

}  // namespace twinspin::csv
