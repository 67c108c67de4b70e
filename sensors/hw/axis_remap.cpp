#include "sensors/hw/axis_remap.h"

#include <cmath>

namespace twinspin::hw {

std::optional<AxisRemap> AxisRemap::parse(const std::array<std::string, 3>& words, std::string* why) {
  AxisRemap r;
  r.C_chip_s_.setZero();
  std::array<bool, 3> used{};
  for (int i = 0; i < 3; ++i) {
    const std::string& w = words[i];
    const bool negative = w.size() == 2 && w[0] == '-';
    const bool positive = w.size() == 1 || (w.size() == 2 && w[0] == '+');
    const char axis = w.empty() ? '?' : w.back();
    if ((!negative && !positive) || axis < 'x' || axis > 'z') {
      if (why != nullptr) *why = "'" + w + "' is not an axis (x, y, z, -x, -y, -z)";
      return std::nullopt;
    }
    const int j = axis - 'x';
    if (used[j]) {
      if (why != nullptr) *why = std::string("chip axis ") + axis + " is named twice";
      return std::nullopt;
    }
    used[j] = true;
    r.C_chip_s_(i, j) = negative ? -1.0 : 1.0;
  }
  if (r.C_chip_s_.determinant() < 0.0) {
    if (why != nullptr) *why = "the axes form a mirror image (determinant -1), not a mounting";
    return std::nullopt;
  }
  return r;
}

std::array<std::string, 3> AxisRemap::words() const {
  std::array<std::string, 3> w;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      if (C_chip_s_(i, j) != 0.0) w[i] = std::string(C_chip_s_(i, j) < 0.0 ? "-" : "") + static_cast<char>('x' + j);
    }
  }
  return w;
}

}  // namespace twinspin::hw
