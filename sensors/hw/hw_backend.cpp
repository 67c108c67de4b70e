#include "sensors/hw/hw_backend.h"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <thread>
#include <vector>

#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include "motor/gpiod_step_generator.h"
#include "sensors/hw/data_ready_lines.h"
#include "sensors/hw/emulated_hw.h"
#include "sensors/hw/gpiod_edge_source.h"
#include "sensors/hw/linux_i2c_bus.h"

namespace twinspin::hw {

namespace {

class RigBackend final : public HwBackend {
 public:
  explicit RigBackend(const hw::HardwareConfig& c) : bus_(c.i2c_bus) {
    std::vector<unsigned> int_lines;
    std::array<int, 2> line_of_imu{-1, -1};
    for (int i = 0; i < 2; ++i) {
      const int line = (i == 0 ? c.imu_a : c.imu_b).int_line;
      if (line >= 0) {
        line_of_imu.at(i) = static_cast<int>(int_lines.size());
        int_lines.push_back(static_cast<unsigned>(line));
      }
    }
    if (!int_lines.empty()) {
      int_.emplace(std::make_unique<hw::GpiodEdgeSource>(c.gpio_chip, int_lines, "twinspin-int"), line_of_imu, clock_);
    }
    for (int i = 0; i < 2; ++i) {
      const hw::EncoderConfig& e = i == 0 ? c.encoder_a : c.encoder_b;
      encoders_[i] =
          std::make_unique<hw::GpiodEdgeSource>(c.gpio_chip, std::vector<unsigned>{e.line_a, e.line_b, e.line_index},
                                                i == 0 ? "twinspin-enc-a" : "twinspin-enc-b");
      const hw::TableConfig& t = i == 0 ? c.table_a : c.table_b;
      steppers_[i] = std::make_unique<motor::GpiodStepGenerator>(t.lines, t.timing, c.step_rt_priority, log_);
    }
  }
  hw::I2cBus& i2c() override { return bus_; }
  [[nodiscard]] const hw::Clock& clock() const override { return clock_; }
  std::optional<double> data_ready(int imu) override { return int_ ? int_->latest(imu) : std::nullopt; }
  motor::StepGenerator& stepper(int table) override { return *steppers_[table]; }
  hw::EdgeEventSource& encoder(int table) override { return *encoders_[table]; }
  // Until the next data-ready edge when an INT line is wired: the sample is read when the
  // chip has it, not up to a poll period later.
  void wait(double dt) override {
    if (int_) {
      int_->wait(dt);
    } else {
      std::this_thread::sleep_for(std::chrono::duration<double>(dt));
    }
  }
  [[nodiscard]] const char* kind() const override { return "rig"; }

 private:
  // Warnings of the step threads (SCHED_FIFO refused) go to stderr.
  std::shared_ptr<spdlog::logger> log_ =
      std::make_shared<spdlog::logger>("hw", std::make_shared<spdlog::sinks::stderr_sink_mt>());
  hw::LinuxI2cBus bus_;
  hw::MonotonicClock clock_;
  std::optional<hw::DataReadyLines> int_;  // the IMUs' INT lines, if wired
  std::array<std::unique_ptr<hw::GpiodEdgeSource>, 2> encoders_;
  std::array<std::unique_ptr<motor::GpiodStepGenerator>, 2> steppers_;
};

}  // namespace

std::unique_ptr<HwBackend> open_rig(const hw::HardwareConfig& config) { return std::make_unique<RigBackend>(config); }

std::unique_ptr<HwBackend> open_emulated(const hw::HardwareConfig& config, const std::set<std::string>& faults) {
  EmulatedHwOptions o;
  o.faults = faults;
  return std::make_unique<EmulatedHw>(config, std::move(o));
}

}  // namespace twinspin::hw
