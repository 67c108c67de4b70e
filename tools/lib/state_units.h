// The unit a person reads each filter state in, from its name (state::names(),
// DATA-FORMATS.md): gyro biases in deg/h, scale errors in ppm, misalignments and delta in
// arcmin, g-sensitivities in deg/s/g, time offsets in ms. A name it does not know is shown
// in SI, so a state added to the layout is still printed.
#pragma once

#include <string_view>

namespace twinspin::tools {

struct DisplayUnit {
  std::string_view label;    // "deg/h", "ppm", ... ("SI" for an unknown state)
  double si_per_unit = 1.0;  // value in SI = value in the unit * si_per_unit
};

[[nodiscard]] DisplayUnit display_unit(std::string_view state_name);

}  // namespace twinspin::tools
