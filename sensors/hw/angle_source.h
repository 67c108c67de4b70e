// Something that knows a table angle at past instants (the quadrature decoder).
#pragma once

#include <optional>

namespace twinspin::hw {

class AngleSource {
 public:
  virtual ~AngleSource() = default;
  /// Angle (rad) at time t (s); empty when not known (too old, or not yet complete).
  [[nodiscard]] virtual std::optional<double> angle_at(double t) const = 0;
  /// Every event before this time (s) has been taken into account.
  [[nodiscard]] virtual double complete_until() const = 0;
};

}  // namespace twinspin::hw
