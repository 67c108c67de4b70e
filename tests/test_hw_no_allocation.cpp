// The hardware hot paths allocate nothing per sample: malloc is interposed in this test
// executable and counted while two MPU6050 drivers read their emulators, an encoder is
// decoded at 10 k edges/s, the aligner makes rows and a table controller runs — in steady
// state (errors may allocate their messages; they are not per sample).
#include <array>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <memory>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "fusion/units.h"
#include "motor/simulated_table.h"
#include "motor/table_controller.h"
#include "sensors/hw/encoder_emulator.h"
#include "sensors/hw/mpu6050_driver.h"
#include "sensors/hw/mpu6050_emulator.h"
#include "sensors/hw/quadrature_decoder.h"
#include "sensors/hw/sample_aligner.h"
#include "tests/support/malloc_counter.h"

namespace twinspin::hw {
namespace {

TEST(HwNoAllocation, DriversDecoderAlignerAndControllerDoNotAllocatePerSample) {
  // GIVEN the rig emulated: two IMUs on one bus, an encoder at 1 rev/s, a table
  VirtualClock clock(10.0);
  EmulatedI2cBus bus(clock);
  auto truth = [](double t0, double t1) {
    ImuTruth t;
    t.gyro = Vec3(0.1 * std::sin(0.5 * (t0 + t1)), 0.02, -0.01);
    t.acc = Vec3(0.0, 0.0, kStandardGravity);
    return t;
  };
  Mpu6050EmulatorOptions ob;
  ob.clock_scale = 0.98;
  Mpu6050Emulator emu_a(clock, {}, truth), emu_b(clock, ob, truth);
  bus.attach(0x68, emu_a);
  bus.attach(0x69, emu_b);
  Mpu6050Options oa, o_b;
  o_b.address = 0x69;
  auto a = std::make_unique<Mpu6050Driver>(bus, clock, oa);
  auto b = std::make_unique<Mpu6050Driver>(bus, clock, o_b);
  ASSERT_TRUE(a->start());
  ASSERT_TRUE(b->start());
  EncoderEmulator enc_emu;
  auto spin = [](double t) { return 2.0 * std::numbers::pi * t; };
  enc_emu.feed(clock.now(), spin(clock.now()));
  auto dec = std::make_unique<QuadratureDecoder>();
  dec->start(enc_emu.levels());
  auto aligner = std::make_unique<SampleAligner>(*dec, *dec);
  motor::SimulatedTable table({}, clock.now());
  motor::TableController controller(table, {});
  controller.start({clock.now(), 0.0, true}, /*home=*/false);

  std::array<ImuSample, 32> buf{};
  std::array<EdgeEvent, 256> edges{};
  std::array<SyncedSample, 64> rows{};
  std::size_t n_rows = 0, n_edges = 0;
  auto step = [&] {
    clock.advance(0.002);
    emu_a.catch_up();
    emu_b.catch_up();
    enc_emu.feed(clock.now(), spin(clock.now()));
    for (std::size_t n = 0; (n = enc_emu.read(edges, std::chrono::nanoseconds(0))) > 0;) {
      {
        for (std::size_t i = 0; i < n; ++i) dec->on_event(edges[i]);
      }
      n_edges += n;
    }
    dec->on_levels(enc_emu.levels());
    for (std::size_t i = 0, n = a->poll(emu_a.last_data_ready(), buf); i < n; ++i) aligner->push_a(buf[i]);
    for (std::size_t i = 0, n = b->poll(emu_b.last_data_ready(), buf); i < n; ++i) aligner->push_b(buf[i]);
    n_rows += aligner->pop(clock.now(), rows);
    table.advance_to(clock.now());
    controller.update({clock.now(), table.angle(), true});
  };
  for (int k = 0; k < 2000; ++k) step();  // 4 s: initialised, periods measured
  ASSERT_EQ(a->health().state, Mpu6050State::kRunning);
  // WHEN 10 s more run
  const std::size_t rows_before = n_rows, edges_before = n_edges;
  g_mallocs = 0;
  g_counting = true;
  for (int k = 0; k < 5000; ++k) step();
  g_counting = false;
  // THEN rows and edges came, and nothing was allocated (the counter itself works)
  EXPECT_GT(n_rows - rows_before, 900u);
  EXPECT_GT(n_edges - edges_before, 90000u);
  EXPECT_EQ(controller.status().state, motor::TableState::kRunning);
  EXPECT_EQ(g_mallocs.load(), 0);
  expect_counter_works();
}

}  // namespace
}  // namespace twinspin::hw
