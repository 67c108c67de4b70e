#include "daemon/rig_backend.h"

#include <chrono>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "sensors/hw/open_errors.h"
#include "twinspin.h"

namespace twinspin::daemon {

namespace {

motor::TableControllerOptions controller_options(const hw::TableConfig& t, const motor::ModulationLaw& law,
                                                 const char* name) {
  motor::TableControllerOptions o = t.controller;
  o.law = law;  // the daemon configuration's tables: section, the one place the law is set
  o.name = name;
  return o;
}

hw::Mpu6050Options imu_options(const hw::ImuConfig& c, const char* name) {
  hw::Mpu6050Options o = c.driver;
  o.name = name;
  return o;
}

}  // namespace

RigHardware::RigHardware(std::unique_ptr<hw::HwBackend> hw, RigSetup setup, std::shared_ptr<spdlog::logger> log)
    : hw_(std::move(hw)),
      setup_(std::move(setup)),
      log_(std::move(log)),
      decoders_{hw::QuadratureDecoder(setup_.rig.hardware.encoder_a.decoder),
                hw::QuadratureDecoder(setup_.rig.hardware.encoder_b.decoder)},
      aligner_(decoders_[0], decoders_[1]) {
  const hw::HardwareConfig& c = setup_.rig.hardware;
  t0_ = hw_->clock().now();
  next_control_ = t0_;
  if (setup_.emulated) pacer_.emplace(setup_.time_scale);
  const std::array<const hw::ImuConfig*, 2> imu_config = {&c.imu_a, &c.imu_b};
  for (int i = 0; i < 2; ++i) {
    const char* name = i == 0 ? "imu_a" : "imu_b";
    imus_[i] = std::make_unique<hw::Mpu6050Driver>(hw_->i2c(), hw_->clock(), imu_options(*imu_config[i], name), log_);
    if (!imus_[i]->start()) {
      log_->warn("{}", hw::explain_absent_imu(name, hw_->i2c().name(), imu_config[i]->driver.address,
                                              imus_[i]->health().last_error));
    }
    decoders_[i].start(hw_->encoder(i).levels());
  }
  tables_[0] = std::make_unique<motor::TableController>(hw_->stepper(0),
                                                        controller_options(c.table_a, setup_.laws.a, "table_a"), log_);
  tables_[1] = std::make_unique<motor::TableController>(hw_->stepper(1),
                                                        controller_options(c.table_b, setup_.laws.b, "table_b"), log_);
}

void RigHardware::request_laws(const motor::ModulationLaw& a, const motor::ModulationLaw& b) {
  const std::lock_guard lock(laws_mutex_);
  pending_a_ = a;
  pending_b_ = b;
  laws_pending_.store(true);
}

bool RigHardware::next(SyncedSample& row, std::int64_t& stamp_ns) {
  if (!realtime_tried_) {  // in the sensor thread, before its first sample
    realtime_tried_ = true;
    if (!setup_.emulated && setup_.rig.realtime_priority > 0) {
      const RealtimeResult r = make_realtime(setup_.rig.realtime_priority);
      realtime_.store(daemon::realtime_code(r));
      if (r.sched_fifo && r.memory_locked) {
        log_->info("sensor thread: {}", r.text);
      } else {
        log_->warn("sensor thread: {}; running without (Health realtime says so)", r.text);
      }
    }
  }
  while (row_pos_ >= row_count_) step();
  row = rows_[row_pos_++];
  if (setup_.duration_s > 0.0 && row.t > setup_.duration_s) return false;
  stamp_ns = pacer_ ? pacer_->wait_for(row.t) : hw::nanoseconds(row.t + t0_);
  return true;
}

void RigHardware::step() {
  if (setup_.before_step) setup_.before_step(hw_->clock().now() - t0_);
  hw_->wait(kPollS);
  const double now = hw_->clock().now();
  read_imus(now);
  read_encoders(now);
  if (setup_.drive_tables) control(now);
  publish_counters();
  aligner_.fill_missing_a(now, imus_[0]->nominal_period());
  row_count_ = aligner_.pop(now, rows_);
  row_pos_ = 0;
  // Angles count from the index once it is seen (decoder zero_at_index): before, they
  // count from wherever the table stood, so the samples start once both tables have
  // passed their index (homing, when the tables are driven here).
  if (!rows_started_) {
    const auto known = [&](int i) {
      const hw::EncoderConfig& e = i == 0 ? setup_.rig.hardware.encoder_a : setup_.rig.hardware.encoder_b;
      return !e.decoder.zero_at_index || decoders_[i].health().index_seen;
    };
    rows_started_ = known(0) && known(1);
    if (!rows_started_) {
      row_count_ = 0;
      return;
    }
    log_->info("both encoders at their index: the samples start");
  }
  for (std::size_t k = 0; k < row_count_; ++k) rows_[k].t -= t0_;
}

void RigHardware::read_imus(double now) {
  (void)now;
  const hw::HardwareConfig& c = setup_.rig.hardware;
  std::array<hw::ImuSample, hw::Mpu6050Driver::kMaxFramesPerRead> buf{};
  for (int i = 0; i < 2; ++i) {
    const hw::AxisRemap& mounting = (i == 0 ? c.imu_a : c.imu_b).mounting;
    const hw::Mpu6050State before = imus_[i]->health().state;
    const std::size_t n = imus_[i]->poll(hw_->data_ready(i), buf);
    for (std::size_t k = 0; k < n; ++k) {
      hw::ImuSample s = buf[k];
      s.gyro = mounting.apply(s.gyro);  // chip axes -> the model's sensor axes
      s.acc = mounting.apply(s.acc);
      if (i == 0) {
        aligner_.push_a(s);
      } else {
        aligner_.push_b(s);
      }
    }
    const hw::Mpu6050State after = imus_[i]->health().state;
    if (after == hw::Mpu6050State::kLost && before != after) {
      log_->warn("imu_{}: lost ({}); re-initialised every {:.3g} s until it answers", i == 0 ? 'a' : 'b',
                 imus_[i]->health().last_error, imus_[i]->options().reinit_interval_s);
    } else if (after == hw::Mpu6050State::kRunning && before == hw::Mpu6050State::kResetting &&
               imus_[i]->health().lost_events > 0) {
      log_->info("imu_{}: answers again, re-initialised", i == 0 ? 'a' : 'b');
    }
  }
}

void RigHardware::read_encoders(double now) {
  std::array<hw::EdgeEvent, 64> ev{};
  for (int i = 0; i < 2; ++i) {
    for (;;) {
      const std::size_t n = hw_->encoder(i).read(ev, std::chrono::nanoseconds(0));
      for (std::size_t k = 0; k < n; ++k) decoders_[i].on_event(ev[k]);
      if (n < ev.size()) break;
    }
    decoders_[i].mark_complete(now);
  }
}

void RigHardware::control(double now) {
  if (now < next_control_) return;
  const double period = 1.0 / kControlHz;
  next_control_ = std::max(next_control_ + period, now);
  std::array<motor::EncoderReading, 2> r;
  for (int i = 0; i < 2; ++i) r[i] = {now, decoders_[i].angle(), decoders_[i].health().index_seen};
  if (laws_pending_.load()) {
    const std::lock_guard lock(laws_mutex_);
    tables_[0]->set_law(pending_a_, r[0]);
    tables_[1]->set_law(pending_b_, r[1]);
    laws_pending_.store(false);
  }
  const bool want = tables_requested.load();
  bool running = false, stalled = false;
  for (int i = 0; i < 2; ++i) {
    control_table(i, r[i], want, now);
    const motor::TableState s = tables_[i]->status().state;
    running = running || s == motor::TableState::kRunning || s == motor::TableState::kHoming;
    stalled = stalled || s == motor::TableState::kStalled;
  }
  tables_running_.store(running);
  stalled_.store(stalled);
}

void RigHardware::control_table(int i, const motor::EncoderReading& r, bool want, double now) {
  motor::TableController& c = *tables_[i];
  if (!want) {
    if (started_[i]) c.stop();
    started_[i] = false;
    return;
  }
  if (!started_[i]) {
    c.start(r, !homed_[i]);  // homing on the index at the first start
    started_[i] = true;
    stall_seen_[i] = false;
    return;
  }
  switch (c.status().state) {
    case motor::TableState::kRunning: homed_[i] = true; [[fallthrough]];
    case motor::TableState::kHoming: c.update(r); break;
    case motor::TableState::kStalled:
      if (!stall_seen_[i]) {
        stall_seen_[i] = true;
        ++stalls_;
        const double step = 2.0 * std::numbers::pi / c.options().steps_per_rev;
        missed_steps_ += static_cast<std::uint64_t>(std::llround(std::abs(c.status().following_error) / step));
        retry_at_[i] = now + setup_.rig.stall_retry_s;
        if (setup_.rig.stall_retry_s > 0.0)
          log_->warn("{}: stopped by the stall; started again in {:.3g} s", c.options().name, setup_.rig.stall_retry_s);
      } else if (setup_.rig.stall_retry_s > 0.0 && now >= retry_at_[i]) {
        log_->info("{}: starting again after the stall", c.options().name);
        c.start(r, false);
        stall_seen_[i] = false;
      }
      break;
    case motor::TableState::kHomingFailed:
    case motor::TableState::kFault: {
      const std::lock_guard lock(fault_mutex_);
      if (fault_.empty()) fault_ = fmt::format("{}: {}", c.options().name, c.status().message);
      break;
    }
    case motor::TableState::kIdle: break;
  }
}

void RigHardware::publish_counters() {
  for (int i = 0; i < 2; ++i) {
    const hw::Mpu6050Health& h = imus_[i]->health();
    overflows_[i].store(h.fifo_overflows, std::memory_order_relaxed);
    bus_errors_[i].store(h.bus_errors, std::memory_order_relaxed);
    lost_events_[i].store(h.lost_events, std::memory_order_relaxed);
    lost_counts_[i].store(decoders_[i].health().lost_counts, std::memory_order_relaxed);
  }
}

SensorCounters RigHardware::counters() const {
  SensorCounters c;
  c.fifo_overflows_a = overflows_[0].load(std::memory_order_relaxed);
  c.fifo_overflows_b = overflows_[1].load(std::memory_order_relaxed);
  c.bus_errors_a = bus_errors_[0].load(std::memory_order_relaxed);
  c.bus_errors_b = bus_errors_[1].load(std::memory_order_relaxed);
  c.lost_counts_a = lost_counts_[0].load(std::memory_order_relaxed);
  c.lost_counts_b = lost_counts_[1].load(std::memory_order_relaxed);
  c.lost_events_a = lost_events_[0].load(std::memory_order_relaxed);
  c.lost_events_b = lost_events_[1].load(std::memory_order_relaxed);
  return c;
}

MotorCounters RigHardware::motor_counters() const { return {stalled_.load(), stalls_.load(), missed_steps_.load()}; }

std::string RigHardware::fault() const {
  const std::lock_guard lock(fault_mutex_);
  return fault_;
}

std::string RigSensors::describe() const {
  const RigSetup& s = rig_->setup();
  const hw::HardwareConfig& c = s.rig.hardware;
  const std::string where = fmt::format("MPU6050 A 0x{:02x}, B 0x{:02x} on {}, encoders on {}", c.imu_a.driver.address,
                                        c.imu_b.driver.address, rig_->hardware().i2c().name(), c.gpio_chip);
  if (!s.emulated) return "rig: " + where;
  return fmt::format("emulated rig: {}, {}", where,
                     s.time_scale == 0.0 ? "virtual clock" : fmt::format("{:.4g}x real time", s.time_scale));
}

std::uint8_t RigSensors::kind() const {
  return rig_->setup().emulated ? twinspin_bus_BACKEND_EMULATED_RIG : twinspin_bus_BACKEND_RIG;
}

std::string RigMotor::describe() const {
  return fmt::format("{} tables (steppers and table controllers, homing on the index)",
                     rig_->setup().emulated ? "emulated" : "rig");
}

}  // namespace twinspin::daemon
