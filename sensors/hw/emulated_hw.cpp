#include "sensors/hw/emulated_hw.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "fusion/units.h"

namespace twinspin::hw {

namespace {

constexpr double kDropProbability = 0.01;  // encoder_x_drops: per edge

/// A still rig on a level bench: gravity up the chip's z axis, a zero-rate offset of a few
/// tenths of a deg/s, 30 degC.
class LevelBench final : public EmulatedMotion {
 public:
  [[nodiscard]] ImuTruth imu(int imu, double /*t0*/, double /*t1*/, const TableTrack& /*table*/) const override {
    ImuTruth t;
    t.gyro = (imu == 0 ? Vec3(0.3, -0.2, 0.1) : Vec3(-0.4, 0.25, 0.05)) * kDeg;
    t.acc = Vec3(0.0, 0.0, kStandardGravity);
    t.temp_c = 30.0;
    return t;
  }
};

}  // namespace

void TableTrack::record(double t, double angle) {
  points_[head_] = {t, angle};
  head_ = (head_ + 1) % kSize;
  if (size_ < kSize) ++size_;
}

double TableTrack::angle(double t) const {
  if (size_ == 0) return 0.0;
  if (t <= at(0).t) return at(0).angle;
  if (t >= at(size_ - 1).t) return at(size_ - 1).angle;
  std::size_t lo = 0, hi = size_ - 1;
  while (hi - lo > 1) {
    const std::size_t mid = (lo + hi) / 2;
    (at(mid).t <= t ? lo : hi) = mid;
  }
  const double w = (t - at(lo).t) / (at(hi).t - at(lo).t);
  return (1.0 - w) * at(lo).angle + w * at(hi).angle;
}

const std::set<std::string>& scheduled_faults() {
  static const std::set<std::string> f = {"imu_a_nack",          "imu_b_nack",     "imu_a_fifo_overflow",
                                          "imu_b_fifo_overflow", "table_a_jammed", "table_b_jammed",
                                          "encoder_a_drops",     "encoder_b_drops"};
  return f;
}

EmulatedHw::EmulatedHw(const HardwareConfig& c, EmulatedHwOptions options) : opt_(std::move(options)), bus_(clock_) {
  for (const auto& f : opt_.faults) {
    if (!emulated_faults().contains(f)) throw std::invalid_argument("unknown emulated fault '" + f + "'");
  }
  if (!opt_.motion) opt_.motion = std::make_shared<LevelBench>();
  auto has = [&](const std::string& f) { return opt_.faults.contains(f); };
  for (int i = 0; i < 2; ++i) {
    const std::string side = i == 0 ? "a" : "b";
    const hw::TableConfig& tc = i == 0 ? c.table_a : c.table_b;
    motor::SimulatedTableOptions so;
    so.microsteps = static_cast<int>(std::lround(tc.controller.steps_per_rev / so.full_steps_per_rev));
    so.max_rate_steps_s = tc.timing.max_rate_steps_s;
    reverse_[i] = tc.controller.reverse;
    // The true angle starts at table_start_rad (the encoder's sign: reverse turns the motor the other way).
    so.start_angle_rad = reverse_[i] ? -opt_.table_start_rad[i] : opt_.table_start_rad[i];
    tables_[i] = std::make_unique<motor::SimulatedTable>(so, clock_.now());
    if (has("table_" + side + "_jammed")) tables_[i]->set_jammed(true);
    if (has("table_" + side + "_overload")) tables_[i]->set_load_torque(0.6);
    tracks_[i].record(run_time(), table_angle(i));

    hw::Mpu6050EmulatorOptions eo;
    eo.clock_scale = i == 0 ? 1.012 : 0.987;  // chips a percent or so off nominal
    if (has("imu_" + side + "_wrong_id")) eo.who_am_i = 0x12;
    const hw::ImuConfig& ic = i == 0 ? c.imu_a : c.imu_b;
    // The truth in the model's sensor axes, then into the chip's (the mounting's inverse).
    const Mat3 C_s_chip = ic.mounting.matrix().transpose();
    imus_[i] = std::make_unique<hw::Mpu6050Emulator>(clock_, eo, [this, i, C_s_chip](double t0, double t1) {
      ImuTruth t = opt_.motion->imu(i, t0 - kStart, t1 - kStart, tracks_[i]);
      t.gyro = C_s_chip * t.gyro;
      t.acc = C_s_chip * t.acc;
      return t;
    });
    if (has("imu_" + side + "_absent")) imus_[i]->set_absent(true);
    bus_.attach(ic.driver.address, *imus_[i]);
    wired_[i] = ic.int_line >= 0;

    const hw::EncoderConfig& ec = i == 0 ? c.encoder_a : c.encoder_b;
    hw::EncoderEmulatorOptions en;
    en.counts_per_rev = ec.decoder.counts_per_rev;
    en.jitter_s = 2e-6;
    en.seed = static_cast<std::uint32_t>(11 + i);
    if (has("encoder_" + side + "_drops")) en.drop_probability = kDropProbability;
    if (has("encoder_" + side + "_no_index")) en.has_index = false;
    encoders_[i] = std::make_unique<hw::EncoderEmulator>(en);
    encoders_[i]->feed(clock_.now(), table_angle(i));
  }
}

std::optional<double> EmulatedHw::data_ready(int imu) {
  if (!wired_[imu]) return std::nullopt;
  imus_[imu]->catch_up();
  return imus_[imu]->last_data_ready();
}

void EmulatedHw::wait(double dt) {
  const double end = clock_.now() + dt;
  while (clock_.now() < end) {
    clock_.set(std::min(end, clock_.now() + opt_.step_s));
    // Tables first: the IMUs' truth over the interval just passed reads their track.
    for (int i = 0; i < 2; ++i) {
      tables_[i]->advance_to(clock_.now());
      tracks_[i].record(run_time(), table_angle(i));
      encoders_[i]->feed(clock_.now(), table_angle(i));
    }
    for (auto& imu : imus_) imu->catch_up();
  }
}

void EmulatedHw::set_fault(const std::string& name, bool on) {
  if (!scheduled_faults().contains(name))
    throw std::invalid_argument("not a schedulable emulated fault: '" + name + "'");
  const int i = name.find("_a_") != std::string::npos ? 0 : 1;
  if (name.starts_with("imu_") && name.ends_with("_nack")) {
    imus_[i]->set_absent(on);
  } else if (name.starts_with("imu_")) {
    if (on) imus_[i]->overflow_fifo();
  } else if (name.starts_with("table_")) {
    tables_[i]->set_jammed(on);
  } else {
    encoders_[i]->set_drop_probability(on ? kDropProbability : 0.0);
  }
}

}  // namespace twinspin::hw
