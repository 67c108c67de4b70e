// One table's motion: homing on the encoder's index, then the limited modulation law
// (table_profile.h) with a gentle closed-loop correction from the encoder, and stall
// detection. A daemon's motor thread calls update() at a steady rate (100 Hz–1 kHz)
// with the latest encoder reading; the controller only commands a step rate, so the
// same class drives the libgpiod generator and the simulated table.
//
// The correction favours smoothness (MODEL.md §5 uses the measured angles, so the table
// need not follow the law exactly): a dead band of a few encoder counts, a low gain and a
// clamp. A stall — commanded (step count) and encoder angle apart by more than
// stall_threshold_rad for longer than stall_time_s — stops the motor and is reported;
// restarting is the caller's decision. So do a step generator that failed (its fault())
// and encoder readings that are not finite for stall_time_s: such a reading never
// reaches the correction or the stall test.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "motor/step_generator.h"
#include "motor/table_profile.h"

namespace spdlog {
class logger;
}

namespace twinspin::motor {

struct TableControllerOptions {
  std::string name = "table";
  double steps_per_rev = 3200.0;  // microsteps per table revolution (200 × 16 × gear)
  bool reverse = false;           // positive steps turn the table negatively (as the encoder counts)
  ModulationLaw law;              // MODEL.md §1
  ProfileLimits limits;
  double correction_gain_per_s = 0.5;
  double correction_deadband_rad = 3.0 * 6.283185307179586 / 10000.0;  // 3 encoder counts
  double max_correction_rad_s = 0.05;
  double stall_threshold_rad = 0.035;  // 2°
  double stall_time_s = 0.3;
  double homing_rate_rad_s = 0.3;
  double homing_timeout_s = 30.0;  // > one revolution at the homing rate
};

enum class TableState { kIdle, kHoming, kRunning, kStalled, kHomingFailed, kFault };
const char* to_string(TableState s);

/// What the motor thread knows of the encoder at one time.
struct EncoderReading {
  double t = 0.0;           // s
  double angle = 0.0;       // rad (relative to the index once it was seen)
  bool index_seen = false;  // the angle is relative to the index
};

struct TableStatus {
  TableState state = TableState::kIdle;
  double t = 0.0;
  Reference reference;
  double encoder_angle = 0.0;    // rad
  double commanded_angle = 0.0;  // rad: steps since start, on the encoder's zero
  double following_error = 0.0;  // rad: commanded - encoder
  double correction = 0.0;       // rad/s added to the reference rate
  double peak_following_error = 0.0;
  std::uint64_t stalls = 0;
  std::uint64_t bad_readings = 0;  // encoder readings skipped: angle or time not finite
  std::string message;             // why it stopped
};

class TableController {
 public:
  TableController(StepGenerator& generator, TableControllerOptions options,
                  std::shared_ptr<spdlog::logger> log = nullptr);

  /// Enables the motor and starts: homing first when `home` (or when the index was never
  /// seen), else the law from where the table is.
  void start(const EncoderReading& r, bool home = true);
  /// Stops the steps and frees the motor.
  void stop();
  /// One control step at r.t.
  void update(const EncoderReading& r);
  /// A new law from r.t on (a calibration run's constant rate, the modulation again): the
  /// law is offset to continue from the reference's angle, which moves onto it within the
  /// profile's limits. While homing or stopped it is the law the next start runs.
  void set_law(const ModulationLaw& law, const EncoderReading& r);

  [[nodiscard]] const TableStatus& status() const { return status_; }
  [[nodiscard]] const TableControllerOptions& options() const { return opt_; }
  /// The law's angle at t (rad), on the time base the law was started on.
  [[nodiscard]] double law_angle(double t) const { return profile_.law_angle(t); }

 private:
  void begin_law(const EncoderReading& r);
  void command(double rate_rad_s);
  void halt(TableState state, const std::string& why);
  [[nodiscard]] double commanded_angle() const;

  StepGenerator& gen_;
  TableControllerOptions opt_;
  std::shared_ptr<spdlog::logger> log_;
  TableProfile profile_;
  TableStatus status_;
  double step_angle_;
  std::int64_t steps_at_sync_ = 0;  // generator position when commanded and encoder were matched
  double angle_at_sync_ = 0.0;
  double homing_started_ = 0.0;
  double stall_since_ = -1.0;
  double bad_since_ = -1.0;  // s (the caller's clock): first of the current run of bad readings
  double last_t_ = 0.0;
};

}  // namespace twinspin::motor
