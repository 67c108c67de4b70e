#include "sensors/hw/hw_backend.h"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <thread>
#include <vector>

#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include "motor/gpiod_step_generator.h"
#include "motor/simulated_table.h"
#include "sensors/hw/encoder_emulator.h"
#include "sensors/hw/gpiod_edge_source.h"
#include "sensors/hw/linux_i2c_bus.h"
#include "sensors/hw/mpu6050_emulator.h"

namespace twinspin::hw {

namespace {

constexpr double kDegree = std::numbers::pi / 180.0;

class RigBackend final : public HwBackend {
 public:
  explicit RigBackend(const hw::HardwareConfig& c) : bus_(c.i2c_bus) {
    std::vector<unsigned> int_lines;
    for (int i = 0; i < 2; ++i) {
      const int line = (i == 0 ? c.imu_a : c.imu_b).int_line;
      if (line >= 0) {
        int_index_[i] = static_cast<int>(int_lines.size());
        int_lines.push_back(static_cast<unsigned>(line));
      }
    }
    if (!int_lines.empty()) int_ = std::make_unique<hw::GpiodEdgeSource>(c.gpio_chip, int_lines, "twinspin-int");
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
  std::optional<double> data_ready(int imu) override {
    if (!int_ || int_index_[imu] < 0) return std::nullopt;
    std::array<hw::EdgeEvent, 32> ev{};
    for (std::size_t n = 0; (n = int_->read(ev, std::chrono::nanoseconds(0))) > 0;) {
      for (std::size_t i = 0; i < n; ++i) {
        if (!ev[i].level) continue;  // rising edges: data ready
        for (int k = 0; k < 2; ++k) {
          if (int_index_[k] == ev[i].line) latest_[k] = hw::seconds(ev[i].t_ns);
        }
      }
    }
    return latest_[imu];
  }
  motor::StepGenerator& stepper(int table) override { return *steppers_[table]; }
  hw::EdgeEventSource& encoder(int table) override { return *encoders_[table]; }
  void wait(double dt) override { std::this_thread::sleep_for(std::chrono::duration<double>(dt)); }
  [[nodiscard]] const char* kind() const override { return "rig"; }

 private:
  // Warnings of the step threads (SCHED_FIFO refused) go to stderr.
  std::shared_ptr<spdlog::logger> log_ =
      std::make_shared<spdlog::logger>("hw", std::make_shared<spdlog::sinks::stderr_sink_mt>());
  hw::LinuxI2cBus bus_;
  hw::MonotonicClock clock_;
  std::unique_ptr<hw::GpiodEdgeSource> int_;
  std::array<int, 2> int_index_{-1, -1};
  std::array<std::optional<double>, 2> latest_{};
  std::array<std::unique_ptr<hw::GpiodEdgeSource>, 2> encoders_;
  std::array<std::unique_ptr<motor::GpiodStepGenerator>, 2> steppers_;
};

class EmulatedBackend final : public HwBackend {
 public:
  EmulatedBackend(const hw::HardwareConfig& c, const std::set<std::string>& faults) : bus_(clock_) {
    for (const auto& f : faults) {
      if (!emulated_faults().contains(f)) throw std::invalid_argument("unknown emulated fault '" + f + "'");
    }
    auto has = [&](const std::string& f) { return faults.contains(f); };
    for (int i = 0; i < 2; ++i) {
      const std::string side = i == 0 ? "a" : "b";
      hw::Mpu6050EmulatorOptions eo;
      eo.clock_scale = i == 0 ? 1.012 : 0.987;  // chips a percent or so off nominal
      if (has("imu_" + side + "_wrong_id")) eo.who_am_i = 0x12;
      // Still on a level bench: gravity up the chip's z axis, a zero-rate offset of a few
      // tenths of a deg/s, 30 degC.
      const Vec3 bias = (i == 0 ? Vec3(0.3, -0.2, 0.1) : Vec3(-0.4, 0.25, 0.05)) * kDegree;
      imus_[i] = std::make_unique<hw::Mpu6050Emulator>(clock_, eo, [bias](double, double) {
        hw::ImuTruth t;
        t.gyro = bias;
        t.acc = Vec3(0.0, 0.0, 9.80665);
        t.temp_c = 30.0;
        return t;
      });
      if (has("imu_" + side + "_absent")) imus_[i]->set_absent(true);
      const hw::ImuConfig& ic = i == 0 ? c.imu_a : c.imu_b;
      bus_.attach(ic.driver.address, *imus_[i]);
      wired_[i] = ic.int_line >= 0;

      const hw::TableConfig& tc = i == 0 ? c.table_a : c.table_b;
      motor::SimulatedTableOptions so;
      so.microsteps = static_cast<int>(std::lround(tc.controller.steps_per_rev / so.full_steps_per_rev));
      so.max_rate_steps_s = tc.timing.max_rate_steps_s;
      tables_[i] = std::make_unique<motor::SimulatedTable>(so, clock_.now());
      if (has("table_" + side + "_jammed")) tables_[i]->set_jammed(true);
      if (has("table_" + side + "_overload")) tables_[i]->set_load_torque(0.6);
      reverse_[i] = tc.controller.reverse;

      const hw::EncoderConfig& ec = i == 0 ? c.encoder_a : c.encoder_b;
      hw::EncoderEmulatorOptions en;
      en.counts_per_rev = ec.decoder.counts_per_rev;
      en.jitter_s = 2e-6;
      en.seed = static_cast<std::uint32_t>(11 + i);
      if (has("encoder_" + side + "_drops")) en.drop_probability = 0.01;
      if (has("encoder_" + side + "_no_index")) en.has_index = false;
      encoders_[i] = std::make_unique<hw::EncoderEmulator>(en);
      encoders_[i]->feed(clock_.now(), table_angle(i));
    }
  }
  hw::I2cBus& i2c() override { return bus_; }
  [[nodiscard]] const hw::Clock& clock() const override { return clock_; }
  std::optional<double> data_ready(int imu) override {
    if (!wired_[imu]) return std::nullopt;
    imus_[imu]->catch_up();
    return imus_[imu]->last_data_ready();
  }
  motor::StepGenerator& stepper(int table) override { return *tables_[table]; }
  hw::EdgeEventSource& encoder(int table) override { return *encoders_[table]; }
  void wait(double dt) override {
    const double end = clock_.now() + dt;
    while (clock_.now() < end) {
      clock_.set(std::min(end, clock_.now() + 2e-4));
      for (int i = 0; i < 2; ++i) {
        imus_[i]->catch_up();
        tables_[i]->advance_to(clock_.now());
        encoders_[i]->feed(clock_.now(), table_angle(i));
      }
    }
  }
  [[nodiscard]] const char* kind() const override { return "emulated"; }

 private:
  [[nodiscard]] double table_angle(int i) const { return reverse_[i] ? -tables_[i]->angle() : tables_[i]->angle(); }

  hw::VirtualClock clock_{1000.0};
  hw::EmulatedI2cBus bus_;
  std::array<std::unique_ptr<hw::Mpu6050Emulator>, 2> imus_;
  std::array<bool, 2> wired_{};
  std::array<std::unique_ptr<motor::SimulatedTable>, 2> tables_;
  std::array<bool, 2> reverse_{};
  std::array<std::unique_ptr<hw::EncoderEmulator>, 2> encoders_;
};

}  // namespace

std::unique_ptr<HwBackend> open_rig(const hw::HardwareConfig& config) { return std::make_unique<RigBackend>(config); }

std::unique_ptr<HwBackend> open_emulated(const hw::HardwareConfig& config, const std::set<std::string>& faults) {
  return std::make_unique<EmulatedBackend>(config, faults);
}

}  // namespace twinspin::hw
