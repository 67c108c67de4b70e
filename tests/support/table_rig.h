// A table controller on the simulated table (motor/), with an encoder of 10 000 counts a
// revolution and its index at table angle 0: the tables of the controller tests and of the
// calibration-run tests, stepped at a fixed dt of the table's own clock.
#pragma once

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

#include "motor/simulated_table.h"
#include "motor/table_controller.h"

namespace twinspin::testing {

inline constexpr double kEncoderCount = 2.0 * std::numbers::pi / 10000.0;  // rad, the encoder's resolution

struct TableRig {
  explicit TableRig(motor::TableControllerOptions o = {}, motor::SimulatedTableOptions so = {})
      : table(so), controller(table, std::move(o)) {}
  motor::EncoderReading read() {
    const double a = table.angle();
    if (!index_seen && a >= index_angle) index_seen = true;  // crossed upwards
    return {table.time(), std::round(a / kEncoderCount) * kEncoderCount, index_seen};
  }
  /// Advances table and controller in steps of dt to `until` (s of the table's clock).
  void run(double until, double dt = 0.002) {
    while (table.time() < until - 1e-12) {
      table.advance_to(table.time() + dt);
      controller.update(read());
      peak_step_rate = std::max(peak_step_rate, std::abs(table.rate()));
    }
  }
  motor::SimulatedTable table;
  motor::TableController controller;
  double index_angle = 0.0;  // the index is at table angle 0 (the encoder's zero)
  bool index_seen = false;
  double peak_step_rate = 0.0;
};

}  // namespace twinspin::testing
