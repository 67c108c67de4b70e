// The MPU6050 driver against the register-level emulator: initialisation sequence,
// WHO_AM_I check, scaling (datasheet sensitivities written out here), FIFO parsing and
// time stamps, overflow recovery, NACK back-off, loss and re-initialisation.
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "fusion/units.h"
#include "sensors/hw/mpu6050_driver.h"
#include "sensors/hw/mpu6050_emulator.h"

namespace twinspin::hw {
namespace {

// A constant reading in the sensor axes.
ImuTruth still_truth() {
  ImuTruth t;
  t.gyro = Vec3(10.0, -20.0, 30.0) * kDeg;
  t.acc = Vec3(0.1, -0.2, 1.0) * kStandardGravity;
  t.temp_c = 30.0;
  return t;
}

// A rate that changes linearly with time from kT0 (the rigs' start): the interval mean is
// the midpoint value, so a sample's value tells the instant it belongs to.
constexpr double kT0 = 100.0;
double ramp_time(double gyro_x) { return kT0 + gyro_x / 0.1; }
ImuTruth ramp_truth(double t0, double t1) {
  ImuTruth t;
  const double mid = 0.5 * (t0 + t1);
  t.gyro = Vec3(0.1 * (mid - kT0), 0.0, 0.0);
  t.acc = Vec3(0.0, 0.0, kStandardGravity);
  return t;
}

struct Rig {
  explicit Rig(
      Mpu6050EmulatorOptions emu_opt = {}, const Mpu6050Options& drv_opt = {},
      ImuTruthFn truth = [](double, double) { return still_truth(); })
      : bus(clock), emu(clock, emu_opt, std::move(truth)), driver(bus, clock, drv_opt) {
    bus.attach(drv_opt.address, emu);
  }
  // Polls every poll_dt (plus jitter drawn from rng if given) for `duration` s; collects samples.
  void run(double duration, double poll_dt, bool with_edges = true, std::mt19937* rng = nullptr) {
    const double end = clock.now() + duration;
    std::uniform_real_distribution<double> jitter(0.0, poll_dt);
    while (clock.now() < end) {
      clock.advance(rng != nullptr ? 0.5 * poll_dt + jitter(*rng) : poll_dt);
      emu.catch_up();
      std::array<ImuSample, 32> buf{};
      const std::size_t n = driver.poll(with_edges ? emu.last_data_ready() : std::nullopt, buf);
      for (std::size_t i = 0; i < n; ++i) samples.push_back(buf[i]);
    }
  }
  VirtualClock clock{kT0};
  EmulatedI2cBus bus;
  Mpu6050Emulator emu;
  Mpu6050Driver driver;
  std::vector<ImuSample> samples;
};

TEST(Mpu6050Driver, InitialisationWritesTheConfiguredRegisters) {
  Mpu6050Options o;
  o.dlpf_cfg = 2;
  o.sample_rate_div = 4;  // 1 kHz / 5 = 200 Hz
  o.gyro_range_dps = 1000;
  o.accel_range_g = 8;
  Rig rig({}, o);
  ASSERT_TRUE(rig.driver.start());
  EXPECT_EQ(rig.driver.health().state, Mpu6050State::kResetting);
  rig.run(0.15, 0.005);
  EXPECT_EQ(rig.driver.health().state, Mpu6050State::kRunning) << rig.driver.health().last_error;
  EXPECT_EQ(rig.emu.reg(0x6B), 0x01);    // PWR_MGMT_1: awake, PLL on gyro X
  EXPECT_EQ(rig.emu.reg(0x19), 4);       // SMPLRT_DIV
  EXPECT_EQ(rig.emu.reg(0x1A), 2);       // CONFIG DLPF_CFG
  EXPECT_EQ(rig.emu.reg(0x1B), 2 << 3);  // FS_SEL 2: 1000 deg/s
  EXPECT_EQ(rig.emu.reg(0x1C), 2 << 3);  // AFS_SEL 2: 8 g
  EXPECT_EQ(rig.emu.reg(0x23), 0xF8);    // FIFO_EN: temp, gyro xyz, accel
  EXPECT_EQ(rig.emu.reg(0x38), 0x01);    // INT_ENABLE: data ready
  EXPECT_EQ(rig.emu.reg(0x6A), 0x40);    // USER_CTRL: FIFO enabled (reset bit self-clears)
  EXPECT_NEAR(rig.driver.nominal_period(), 5e-3, 1e-12);
}

TEST(Mpu6050Driver, WhoAmIIsCheckedAgainstTheAcceptedIds) {
  Mpu6050EmulatorOptions clone;
  clone.who_am_i = 0x70;
  Rig accepted(clone);
  EXPECT_TRUE(accepted.driver.start());

  Mpu6050EmulatorOptions foreign;
  foreign.who_am_i = 0x12;
  Rig rejected(foreign);
  EXPECT_FALSE(rejected.driver.start());
  EXPECT_EQ(rejected.driver.health().state, Mpu6050State::kLost);
  EXPECT_NE(rejected.driver.health().last_error.find("0x12"), std::string::npos) << rejected.driver.health().last_error;
  EXPECT_NE(rejected.driver.health().last_error.find("address 0x68"), std::string::npos);
}

TEST(Mpu6050Driver, ScalesToSiInTheSensorAxes) {
  for (int range : {250, 500, 1000, 2000}) {
    Mpu6050Options o;
    o.gyro_range_dps = range;
    o.accel_range_g = 2;
    Rig rig({}, o);
    ASSERT_TRUE(rig.driver.start());
    rig.run(0.5, 0.005);
    ASSERT_GT(rig.samples.size(), 30u) << rig.driver.health().last_error;
    // Datasheet sensitivities (PS-MPU-6000A §6.1, §6.2): 131 / 65.5 / 32.8 / 16.4 LSB per deg/s, 16384 LSB/g.
    const double lsb_per_dps = range == 250 ? 131.0 : range == 500 ? 65.5 : range == 1000 ? 32.8 : 16.4;
    const ImuSample& s = rig.samples.back();
    const ImuTruth truth = still_truth();
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(s.gyro[k], truth.gyro[k], 0.5 / lsb_per_dps * kDeg + 1e-12) << "range " << range;
      EXPECT_NEAR(s.acc[k], truth.acc[k], 0.5 / 16384.0 * kStandardGravity + 1e-12);
    }
    EXPECT_NEAR(s.temp_c, 30.0, 0.5 / 340.0 + 1e-9);
  }
}

TEST(Mpu6050Driver, FifoFramesAreParsedInOrderAndStampedFromTheDataReadyEdge) {
  Mpu6050EmulatorOptions e;
  e.clock_scale = 1.03;  // the chip runs 3 % fast
  Rig rig(e, {}, ramp_truth);
  ASSERT_TRUE(rig.driver.start());
  rig.run(5.0, 0.013);  // reads span several samples each
  ASSERT_GT(rig.samples.size(), 450u);
  const double delay = 4.8e-3;  // DLPF_CFG 3 group delay
  double worst_ramp = 0.0;
  for (std::size_t i = 1; i < rig.samples.size(); ++i) {
    const ImuSample& s = rig.samples[i];
    EXPECT_EQ(s.sequence, rig.samples[i - 1].sequence + 1);
    EXPECT_GT(s.t, rig.samples[i - 1].t);
    // The ramp's value says which instant the chip averaged around: it must match the stamp.
    worst_ramp = std::max(worst_ramp, std::abs(ramp_time(s.gyro.x()) - (s.t - 0.5 * s.dt)));
  }
  // Gyro quantisation at 500 deg/s is 0.0153 deg/s = 2.7e-4 rad/s, i.e. 2.7 ms on this ramp
  // (half an LSB: 1.3 ms): the ramp checks frame order and parsing coarsely, the emulator's
  // record of its sample instants checks the stamps finely.
  EXPECT_LT(worst_ramp, 1.5e-3);
  const std::uint64_t first = rig.emu.samples_generated() - rig.samples.size() - rig.emu.fifo_count() / 14;
  double worst_start = 0.0, worst_stamp = 0.0;
  for (const ImuSample& s : rig.samples) {
    const double err = std::abs(s.t - (rig.emu.sample_time(first + s.sequence) - delay));
    // Until the period is measured (the first envelope window of 32 reads closes, then 50
    // samples more: about 1 s), older frames of a batch are back-dated with the nominal
    // 10 ms: 3 % of a period off per frame.
    double& worst = s.sequence < 100 ? worst_start : worst_stamp;
    worst = std::max(worst, err);
  }
  EXPECT_LT(worst_start, 0.1 * 0.01);
  EXPECT_LT(worst_stamp, 1e-6) << "edge-stamped samples must sit on the chip's sample instants";
  EXPECT_NEAR(rig.driver.sample_period() / (0.01 / 1.03), 1.0, 1e-6);
}

TEST(Mpu6050Driver, WithoutTheEdgeStampsFollowTheDriftingChipClock) {
  Mpu6050EmulatorOptions e;
  e.clock_scale = 0.97;
  e.clock_drift_per_s = 2e-4;  // 0.02 %/s: a warming chip
  Rig rig(e, {}, ramp_truth);
  std::mt19937 rng(7);
  ASSERT_TRUE(rig.driver.start());
  rig.run(60.0, 0.02, /*with_edges=*/false, &rng);
  ASSERT_GT(rig.samples.size(), 5000u);
  const std::uint64_t first = rig.emu.samples_generated() - rig.samples.size() - rig.emu.fifo_count() / 14;
  double worst = 0.0, sum = 0.0;
  int n = 0;
  for (const ImuSample& s : rig.samples) {
    if (s.t < rig.clock.now() - 40.0) continue;  // after 20 s of convergence
    const double err = s.t - (rig.emu.sample_time(first + s.sequence) - 4.8e-3);
    worst = std::max(worst, std::abs(err));
    sum += err;
    ++n;
  }
  ASSERT_GT(n, 3000);
  const double period = rig.emu.sample_period();
  RecordProperty("reconstructed_stamp_worst_error_ms", std::to_string(worst * 1e3));
  RecordProperty("reconstructed_stamp_mean_error_ms", std::to_string(sum / n * 1e3));
  EXPECT_LT(worst, 0.25 * period) << "worst stamp error " << worst * 1e3 << " ms, mean " << sum / n * 1e3 << " ms";
  EXPECT_NEAR(rig.driver.sample_period() / period, 1.0, 2e-3);
}

TEST(Mpu6050Driver, FifoOverflowIsCountedAndRecoveredByAReset) {
  Rig rig({}, {}, ramp_truth);
  ASSERT_TRUE(rig.driver.start());
  rig.run(1.0, 0.01);
  const std::size_t before = rig.samples.size();
  const std::uint64_t seq_before = rig.samples.back().sequence;
  rig.clock.advance(1.5);  // 150 frames of 14 bytes: the 1024-byte FIFO overflows
  rig.emu.catch_up();
  EXPECT_GT(rig.emu.fifo_bytes_lost(), 0u);
  rig.run(1.0, 0.01);
  EXPECT_EQ(rig.driver.health().fifo_overflows, 1u);
  EXPECT_EQ(rig.driver.health().state, Mpu6050State::kRunning);
  ASSERT_GT(rig.samples.size(), before + 80);
  // No sample from the overflowed FIFO is delivered; numbering skips the lost ones.
  const ImuSample& after = rig.samples[before];
  EXPECT_GT(after.t, rig.samples[before - 1].t + 1.4);
  EXPECT_NEAR(static_cast<double>(after.sequence - seq_before), (after.t - rig.samples[before - 1].t) / 0.01, 1.0);
  for (std::size_t i = before; i < rig.samples.size(); ++i)
    EXPECT_NEAR(ramp_time(rig.samples[i].gyro.x()), rig.samples[i].t - 0.005, 3e-3);
}

TEST(Mpu6050Driver, BusErrorsAreRetriedWithADoublingBackOff) {
  Rig rig;
  ASSERT_TRUE(rig.driver.start());
  rig.run(0.5, 0.001);
  ASSERT_EQ(rig.driver.health().state, Mpu6050State::kRunning);
  const std::size_t before = rig.samples.size();
  rig.emu.fail_next(4, I2cStatus::kNack);
  const double t_fail = rig.clock.now();
  double t_recovered = -1.0;
  std::vector<double> backoff_starts;
  Mpu6050State last = Mpu6050State::kRunning;
  while (rig.clock.now() < t_fail + 0.1) {
    rig.run(1e-4, 1e-4);
    const Mpu6050State s = rig.driver.health().state;
    if (s == Mpu6050State::kBackoff && last != Mpu6050State::kBackoff) backoff_starts.push_back(rig.clock.now());
    if (s == Mpu6050State::kRunning && rig.samples.size() > before && t_recovered < 0.0) t_recovered = rig.clock.now();
    last = s;
  }
  EXPECT_EQ(rig.driver.health().bus_errors, 4u);
  EXPECT_EQ(rig.driver.health().consecutive_failures, 0);
  ASSERT_GT(t_recovered, 0.0);
  // Retries wait 1, 2, 4, 8 ms: recovery no sooner than 15 ms after the first failure.
  EXPECT_GE(t_recovered - t_fail, 0.015);
  EXPECT_LT(t_recovered - t_fail, 0.030);
  EXPECT_NE(rig.driver.health().last_error.find("no acknowledge"), std::string::npos);
}

TEST(Mpu6050Driver, ALostDeviceIsReportedAndReinitialisedWhileTheOtherKeepsRunning) {
  VirtualClock clock(10.0);
  EmulatedI2cBus bus(clock);
  Mpu6050Emulator emu_a(clock, {}, [](double, double) { return still_truth(); });
  Mpu6050Emulator emu_b(clock, {}, [](double, double) { return still_truth(); });
  bus.attach(0x68, emu_a);
  bus.attach(0x69, emu_b);
  Mpu6050Options oa, ob;
  oa.name = "imu_a";
  ob.name = "imu_b";
  ob.address = 0x69;
  Mpu6050Driver a(bus, clock, oa), b(bus, clock, ob);
  ASSERT_TRUE(a.start());
  ASSERT_TRUE(b.start());
  std::size_t got_a = 0, got_b = 0;
  auto run = [&](double duration) {
    const double end = clock.now() + duration;
    while (clock.now() < end) {
      clock.advance(0.005);
      std::array<ImuSample, 16> buf{};
      got_a += a.poll(emu_a.last_data_ready(), buf);
      got_b += b.poll(emu_b.last_data_ready(), buf);
    }
  };
  run(0.5);
  ASSERT_EQ(a.health().state, Mpu6050State::kRunning);
  emu_a.set_absent(true);  // A's wire comes loose
  const std::size_t b_before = got_b, a_before = got_a;
  run(2.0);
  EXPECT_EQ(a.health().state, Mpu6050State::kLost);
  EXPECT_EQ(a.health().lost_events, 1u);
  EXPECT_EQ(got_a, a_before);
  EXPECT_NEAR(static_cast<double>(got_b - b_before), 200.0, 3.0) << "IMU B must keep its 100 Hz";
  EXPECT_EQ(b.health().bus_errors, 0u);
  emu_a.set_absent(false);
  emu_a.power_cycle();  // it comes back from a power-on reset
  run(1.5);
  EXPECT_EQ(a.health().state, Mpu6050State::kRunning) << a.health().last_error;
  EXPECT_GE(a.health().reinits, 1u);
  EXPECT_GT(got_a, a_before + 50);
}

TEST(Mpu6050Driver, AChangedConfigurationRegisterTriggersAFullReinitialisation) {
  Rig rig;
  ASSERT_TRUE(rig.driver.start());
  rig.run(0.5, 0.005);
  rig.emu.corrupt_register(0x1B, 0x18);  // GYRO_CONFIG to 2000 deg/s behind the driver's back
  rig.run(1.5, 0.005);                   // eight registers, one every 100 ms
  EXPECT_EQ(rig.driver.health().readback_mismatches, 1u);
  EXPECT_EQ(rig.driver.health().reinits, 1u);
  EXPECT_EQ(rig.emu.reg(0x1B), 0x08);
  EXPECT_EQ(rig.driver.health().state, Mpu6050State::kRunning);
  EXPECT_NEAR(rig.samples.back().gyro.z(), 30.0 * kDeg, 1e-3);
}

TEST(Mpu6050Driver, ASilentPowerOnResetIsNoticedFromTheMissingData) {
  Rig rig;
  ASSERT_TRUE(rig.driver.start());
  rig.run(0.5, 0.005);
  rig.emu.power_cycle();  // asleep, FIFO off: no data, no error on the bus
  const std::size_t before = rig.samples.size();
  rig.run(1.0, 0.005);
  EXPECT_GE(rig.driver.health().reinits, 1u);
  EXPECT_EQ(rig.driver.health().state, Mpu6050State::kRunning);
  EXPECT_GT(rig.samples.size(), before + 50);
}

}  // namespace
}  // namespace twinspin::hw
