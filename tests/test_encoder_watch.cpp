// An encoder's Health state from its counters (daemon/encoder_watch.h).
#include <gtest/gtest.h>

#include "daemon/encoder_watch.h"

namespace twinspin::daemon {
namespace {

TEST(EncoderWatch, LostBeforeSamplesDegradedForTheHoldAfterLostCountsThenOk) {
  EncoderWatch w;
  // no sample yet: lost
  EXPECT_EQ(w.state(false, 0, 0.0), twinspin_bus_DEVICE_LOST);
  // samples, nothing lost: ok
  EXPECT_EQ(w.state(true, 0, 1.0), twinspin_bus_DEVICE_OK);
  // 4 counts lost at an index pulse at t = 20 s: degraded then and for the hold after
  EXPECT_EQ(w.state(true, 4, 20.0), twinspin_bus_DEVICE_DEGRADED);
  EXPECT_EQ(w.state(true, 4, 20.0 + 0.9 * EncoderWatch::kHold_s), twinspin_bus_DEVICE_DEGRADED);
  // no new loss for the whole hold: ok again
  EXPECT_EQ(w.state(true, 4, 20.0 + EncoderWatch::kHold_s), twinspin_bus_DEVICE_OK);
  // a new loss restarts the hold
  EXPECT_EQ(w.state(true, 5, 40.0), twinspin_bus_DEVICE_DEGRADED);
  EXPECT_EQ(w.state(true, 5, 45.0), twinspin_bus_DEVICE_DEGRADED);
  EXPECT_EQ(w.state(true, 5, 51.0), twinspin_bus_DEVICE_OK);
}

}  // namespace
}  // namespace twinspin::daemon
