// Faults at the steppers: rates the step timing cannot use (NaN, inf, denormal), a GPIO
// chip that vanishes under the step thread (it stops and reports; the controller stops
// the table on it), and encoder angles that are not finite (never reach the controller's
// correction; the table stops when they persist).
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <system_error>
#include <thread>

#include <gtest/gtest.h>

#include "motor/gpiod_step_generator.h"
#include "motor/simulated_table.h"
#include "motor/table_controller.h"
#include "tests/support/eventually.h"

namespace twinspin::motor {
namespace {

using twinspin::testing::eventually;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

/// Output lines that count the steps and fail (as libgpiod does when the chip is gone:
/// ENODEV) from the fail_after-th STEP edge on, every line.
struct FlakyOutputs final : StepOutputs {
  std::atomic<long> steps{0}, fail_after{1L << 40};
  std::atomic<int> enable_level{-1};
  void check() const {
    if (steps.load() >= fail_after.load()) throw std::system_error(ENODEV, std::generic_category(), "gpiochip0");
  }
  void step(int level) override {
    check();
    if (level == 1) ++steps;
  }
  void dir(int /*level*/) override { check(); }
  void enable(int level) override {
    check();
    enable_level = level;
  }
};

TEST(StepTiming, RatesThatAreNotFiniteStopAndTinyRatesGiveABoundedPeriod) {
  EXPECT_EQ(sanitized_rate(kNaN, 20000.0), 0.0);
  EXPECT_EQ(sanitized_rate(kInf, 20000.0), 0.0);
  EXPECT_EQ(sanitized_rate(-kInf, 20000.0), 0.0);
  EXPECT_EQ(sanitized_rate(-3e4, 20000.0), -20000.0);
  EXPECT_EQ(sanitized_rate(1234.5, 20000.0), 1234.5);
  EXPECT_EQ(step_period_ns(1000.0), 1000000);
  EXPECT_EQ(step_period_ns(-1000.0), 1000000);
  EXPECT_EQ(step_period_ns(1e-300), kMaxStepPeriodNs);  // 1e309 ns: beyond int64
  EXPECT_EQ(step_period_ns(std::numeric_limits<double>::denorm_min()), kMaxStepPeriodNs);
  EXPECT_EQ(step_period_ns(1e-3), kMaxStepPeriodNs);
}

TEST(StepGenerator, NonFiniteRatesAreZeroOnBothGenerators) {
  SimulatedTable table;
  table.set_rate(kNaN);
  EXPECT_EQ(table.rate(), 0.0);
  table.set_rate(kInf);
  EXPECT_EQ(table.rate(), 0.0);

  auto out = std::make_unique<FlakyOutputs>();
  FlakyOutputs& lines = *out;
  GpiodStepGenerator gen(std::move(out), {}, {}, 0);
  gen.enable(true);
  gen.set_rate(kNaN);
  EXPECT_EQ(gen.rate(), 0.0);
  gen.set_rate(1e-300);  // one step in 1e300 s: the thread waits, it does not step
  EXPECT_EQ(gen.rate(), 1e-300);
  gen.set_rate(2000.0);
  ASSERT_TRUE(eventually(20.0, [&] { return lines.steps.load() >= 20; })) << "the step thread stopped stepping";
  EXPECT_TRUE(gen.fault().empty());
}

TEST(StepGenerator, AVanishedGpioChipStopsTheThreadWhichReportsAndTheControllerStopsTheTable) {
  // GIVEN a generator stepping a table under the controller
  auto out = std::make_unique<FlakyOutputs>();
  FlakyOutputs& lines = *out;
  GpiodStepGenerator gen(std::move(out), {}, {}, 0);
  TableControllerOptions o;
  o.stall_threshold_rad = 1e3;  // the encoder below does not move: no stall in this test
  TableController controller(gen, o);
  controller.start({0.0, 0.0, true}, /*home=*/false);
  ASSERT_EQ(controller.status().state, TableState::kRunning);
  gen.set_rate(3000.0);
  ASSERT_TRUE(eventually(20.0, [&] { return lines.steps.load() >= 10; }));

  // WHEN every line fails from the next step on (the chip vanished)
  lines.fail_after = lines.steps.load() + 1;

  // THEN the thread stops and says why, instead of std::terminate
  ASSERT_TRUE(eventually(20.0, [&] { return !gen.fault().empty(); }));
  EXPECT_NE(gen.fault().find("gpiochip0"), std::string::npos) << gen.fault();
  EXPECT_EQ(gen.rate(), 0.0);
  EXPECT_FALSE(gen.enabled());
  const long steps_at_fault = lines.steps.load();
  gen.set_rate(3000.0);  // no effect any more
  EXPECT_EQ(gen.rate(), 0.0);
  gen.enable(true);  // neither: and it does not throw
  EXPECT_FALSE(gen.enabled());

  // AND the controller stops the table with the generator's reason
  controller.update({0.01, 0.0, true});
  EXPECT_EQ(controller.status().state, TableState::kFault);
  EXPECT_NE(controller.status().message.find("step generator"), std::string::npos) << controller.status().message;
  EXPECT_EQ(lines.steps.load(), steps_at_fault);
}

TEST(TableController, NonFiniteEncoderAnglesNeverReachTheCorrectionAndStopTheTableWhenTheyPersist) {
  SimulatedTableOptions so;
  SimulatedTable table(so);
  TableControllerOptions o;
  TableController controller(table, o);
  constexpr double kCount = 6.283185307179586 / 10000.0;
  auto reading = [&](double angle) { return EncoderReading{table.time(), angle, true}; };
  controller.start(reading(0.0), /*home=*/false);
  for (int k = 0; k < 500; ++k) {  // 1 s on the law
    table.advance_to(table.time() + 0.002);
    controller.update(reading(std::round(table.angle() / kCount) * kCount));
  }
  ASSERT_EQ(controller.status().state, TableState::kRunning) << controller.status().message;

  // WHEN the encoder angles turn NaN (a broken correction table) for less than stall_time_s
  const double rate_before = table.rate();
  for (int k = 0; k < 50; ++k) {  // 0.1 s
    table.advance_to(table.time() + 0.002);
    controller.update(reading(kNaN));
  }
  // THEN the command stands, finite, and the table runs on
  EXPECT_EQ(table.rate(), rate_before);
  EXPECT_EQ(controller.status().state, TableState::kRunning);
  EXPECT_EQ(controller.status().bad_readings, 50u);
  EXPECT_TRUE(std::isfinite(controller.status().following_error));

  // AND a good reading resumes the control; a run of NaN as long as stall_time_s stops the table
  table.advance_to(table.time() + 0.002);
  controller.update(reading(std::round(table.angle() / kCount) * kCount));
  EXPECT_EQ(controller.status().state, TableState::kRunning);
  for (int k = 0; k < 200 && controller.status().state == TableState::kRunning; ++k) {
    table.advance_to(table.time() + 0.002);
    controller.update(reading(kInf));
  }
  EXPECT_EQ(controller.status().state, TableState::kFault);
  EXPECT_NE(controller.status().message.find("not finite"), std::string::npos) << controller.status().message;
  EXPECT_FALSE(table.enabled());
  EXPECT_EQ(table.rate(), 0.0);
}

}  // namespace
}  // namespace twinspin::motor
