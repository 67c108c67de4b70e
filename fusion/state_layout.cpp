#include "fusion/state_layout.h"

namespace twinspin::state {

const std::array<std::string_view, kN>& names() {
  // Order follows the offsets above; C blocks are column-stacked, so ca_11, ca_21, ca_31, ca_12 ...
  static constexpr std::array<std::string_view, kN> kNames = {
      "phi_a", "phi_b", "ca_11",   "ca_21",   "ca_31",   "ca_12",   "ca_22",   "ca_32",   "ca_13",
      "ca_23", "ca_33", "eps_a_x", "eps_a_y", "eps_a_z", "cb_11",   "cb_21",   "cb_31",   "cb_12",
      "cb_22", "cb_32", "cb_13",   "cb_23",   "cb_33",   "eps_b_x", "eps_b_y", "eps_b_z", "delta"};
  return kNames;
}

}  // namespace twinspin::state
