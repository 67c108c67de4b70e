#include "fusion/state_layout.h"

namespace twinspin::state {

const std::array<std::string_view, kN>& names() {
  // Order follows the offsets above; C blocks are column-stacked, so ca_11, ca_21, ca_31, ca_12 ...
  static constexpr std::array<std::string_view, kN> kNames = {
      "phi_a",   "phi_b",   "ca_11",   "ca_21",   "ca_31",   "ca_12",   "ca_22",   "ca_32",   "ca_13",   "ca_23",
      "ca_33",   "eps_a_x", "eps_a_y", "eps_a_z", "cb_11",   "cb_21",   "cb_31",   "cb_12",   "cb_22",   "cb_32",
      "cb_13",   "cb_23",   "cb_33",   "eps_b_x", "eps_b_y", "eps_b_z", "delta",   "gs_a_11", "gs_a_21", "gs_a_31",
      "gs_a_12", "gs_a_22", "gs_a_32", "gs_a_13", "gs_a_23", "gs_a_33", "gs_b_11", "gs_b_21", "gs_b_31", "gs_b_12",
      "gs_b_22", "gs_b_32", "gs_b_13", "gs_b_23", "gs_b_33", "tau_b"};
  return kNames;
}

}  // namespace twinspin::state
