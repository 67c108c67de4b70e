// The hardware a check or a daemon talks to, as one object: the I2C bus with both IMUs,
// their data-ready lines, both steppers and both encoders — either the rig's (i2c-dev,
// libgpiod) or the emulators on a virtual clock (with faults to inject), so that
// twinspin-hwcheck and its tests run the same code.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <set>
#include <string>

#include "motor/step_generator.h"
#include "sensors/hw/clock.h"
#include "sensors/hw/edge_events.h"
#include "sensors/hw/hardware_config.h"
#include "sensors/hw/i2c_bus.h"

namespace twinspin::hw {

class HwBackend {
 public:
  virtual ~HwBackend() = default;
  virtual hw::I2cBus& i2c() = 0;
  [[nodiscard]] virtual const hw::Clock& clock() const = 0;
  /// Time of the latest data-ready edge of IMU 0 (A) or 1 (B), if its INT line is wired.
  virtual std::optional<double> data_ready(int imu) = 0;
  virtual motor::StepGenerator& stepper(int table) = 0;
  virtual hw::EdgeEventSource& encoder(int table) = 0;
  /// Lets dt seconds pass (sleeps on the rig; advances the emulators).
  virtual void wait(double dt) = 0;
  /// "rig" or "emulated".
  [[nodiscard]] virtual const char* kind() const = 0;
};

/// The rig: opens the bus and requests the lines; throws std::runtime_error /
/// std::system_error naming the device when it cannot.
std::unique_ptr<HwBackend> open_rig(const hw::HardwareConfig& config);

/// Faults the emulated rig can have (twinspin-hwcheck --emulate-fault).
inline const std::set<std::string>& emulated_faults() {
  static const std::set<std::string> f = {"imu_a_absent",     "imu_b_absent",       "imu_a_wrong_id",
                                          "imu_b_wrong_id",   "table_a_jammed",     "table_b_jammed",
                                          "table_a_overload", "table_b_overload",   "encoder_a_drops",
                                          "encoder_b_drops",  "encoder_a_no_index", "encoder_b_no_index"};
  return f;
}
/// The emulated rig, still, with the given faults (names from emulated_faults()).
std::unique_ptr<HwBackend> open_emulated(const hw::HardwareConfig& config, const std::set<std::string>& faults);

}  // namespace twinspin::hw
