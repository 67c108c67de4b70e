// A sensor's mounting: which chip axis (with sign) lies along each axis of the frame the
// model calls the sensor frame sA / sB (the platform frame up to the small misalignment
// the filter estimates, MODEL.md §4). Mounting a chip in 90° steps gives one of the 24
// proper rotations; a mirror (det −1) cannot be mounted and is refused.
#pragma once

#include <array>
#include <optional>
#include <string>

#include "fusion/frames.h"

namespace twinspin::hw {

class AxisRemap {
 public:
  /// The identity: chip axes are the sensor axes.
  AxisRemap() = default;
  /// From three words such as {"x", "-z", "y"}: model axis i = the named chip axis.
  /// Empty (with *why set) unless each chip axis is named once and the result is a rotation.
  static std::optional<AxisRemap> parse(const std::array<std::string, 3>& words, std::string* why);

  /// v in the model's sensor axes from v in the chip's axes.
  [[nodiscard]] Vec3 apply(const Vec3& chip) const { return C_chip_s_ * chip; }
  [[nodiscard]] const Mat3& matrix() const { return C_chip_s_; }
  /// The words parse() takes ("x", "-z", "y").
  [[nodiscard]] std::array<std::string, 3> words() const;

 private:
  Mat3 C_chip_s_ = Mat3::Identity();
};

}  // namespace twinspin::hw
