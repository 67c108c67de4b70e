// DataReadyLines (sensors/hw/data_ready_lines.h): the rig's sensor loop waits on the IMUs'
// INT lines. Its edges come from a scripted source on a virtual clock, which waits like
// the kernel's event fd: until the next edge or the timeout.
#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "sensors/hw/data_ready_lines.h"

namespace twinspin::hw {
namespace {

class ScriptedEdges final : public EdgeEventSource {
 public:
  ScriptedEdges(VirtualClock& clock, std::vector<EdgeEvent> events, std::vector<double>& timeouts_s)
      : clock_(clock), events_(std::move(events)), timeouts_s_(timeouts_s) {}

  std::size_t read(std::span<EdgeEvent> out, std::chrono::nanoseconds timeout) override {
    timeouts_s_.push_back(1e-9 * static_cast<double>(timeout.count()));
    if (next_ < events_.size() && seconds(events_[next_].t_ns) > clock_.now()) {
      // Nothing pending: wait for the next edge, or the whole timeout.
      const double wake = seconds(events_[next_].t_ns);
      if (wake > clock_.now() + seconds(timeout.count())) {
        clock_.advance(seconds(timeout.count()));
        return 0;
      }
      clock_.set(wake);
    } else if (next_ >= events_.size()) {
      clock_.advance(seconds(timeout.count()));
      return 0;
    }
    std::size_t n = 0;
    while (n < out.size() && next_ < events_.size() && seconds(events_[next_].t_ns) <= clock_.now())
      out[n++] = events_[next_++];
    return n;
  }
  LineLevels levels() override { return {}; }

 private:
  VirtualClock& clock_;
  std::vector<EdgeEvent> events_;
  std::size_t next_ = 0;
  std::vector<double>& timeouts_s_;
};

EdgeEvent edge(double t_s, std::uint8_t line, bool rising) { return {nanoseconds(t_s), line, rising}; }

struct Lines {
  VirtualClock clock{10.0};
  std::vector<double> timeouts_s;
  std::unique_ptr<DataReadyLines> lines;
  Lines(std::vector<EdgeEvent> events, std::array<int, 2> line_of_imu) {
    lines = std::make_unique<DataReadyLines>(std::make_unique<ScriptedEdges>(clock, std::move(events), timeouts_s),
                                             line_of_imu, clock);
  }
};

TEST(DataReadyLines, AWaitEndsAtTheFirstRisingEdgeAndItStampsItsImu) {
  // GIVEN IMU A on line 0 and IMU B on line 1; A's line falls at +0.2 ms, B's rises at +0.5 ms
  Lines l({edge(10.0002, 0, false), edge(10.0005, 1, true), edge(10.0009, 0, true)}, {0, 1});
  // WHEN the sensor loop waits up to 1 ms
  // THEN the wait ends with B's rising edge, not with A's falling one
  EXPECT_TRUE(l.lines->wait(0.001));
  EXPECT_DOUBLE_EQ(l.clock.now(), 10.0005);
  // AND it stamps B only; A has had no rising edge yet
  EXPECT_DOUBLE_EQ(l.lines->latest(1).value_or(-1.0), 10.0005);
  EXPECT_FALSE(l.lines->latest(0).has_value());
  // AND after the falling edge it waited only for the time left of the 1 ms (the reads
  // without a timeout take what is pending after each wake-up)
  std::vector<double> waits;
  for (const double t : l.timeouts_s)
    if (t > 0.0) waits.push_back(t);
  ASSERT_EQ(waits.size(), 2U);
  EXPECT_NEAR(waits[0], 0.001, 1e-9);
  EXPECT_NEAR(waits[1], 0.0008, 1e-9);
  // AND the next wait ends at A's rising edge
  EXPECT_TRUE(l.lines->wait(0.001));
  EXPECT_DOUBLE_EQ(l.lines->latest(0).value_or(-1.0), 10.0009);
}

TEST(DataReadyLines, WithoutARisingEdgeTheWaitLastsItsTime) {
  // GIVEN only a falling edge within the next millisecond
  Lines l({edge(10.0003, 0, false), edge(10.005, 0, true)}, {0, 1});
  // WHEN the loop waits 1 ms
  // THEN the wait reports no edge and returns after the 1 ms
  EXPECT_FALSE(l.lines->wait(0.001));
  EXPECT_NEAR(l.clock.now(), 10.001, 1e-9);
  EXPECT_FALSE(l.lines->latest(0).has_value());
}

TEST(DataReadyLines, AnUnwiredImuHasNoStampAndItsLineDoesNotEndTheWait) {
  // GIVEN IMU B's INT not wired, and a rising edge on a line index no IMU has
  Lines l({edge(10.0002, 1, true), edge(10.0004, 0, true)}, {0, -1});
  // THEN the wait ends at A's edge, and B never has a stamp
  EXPECT_TRUE(l.lines->wait(0.001));
  EXPECT_DOUBLE_EQ(l.clock.now(), 10.0004);
  EXPECT_DOUBLE_EQ(l.lines->latest(0).value_or(-1.0), 10.0004);
  EXPECT_FALSE(l.lines->latest(1).has_value());
}

TEST(DataReadyLines, LatestReadsWhatIsPendingWithoutWaiting) {
  // GIVEN two rising edges of A that have already happened and one to come
  Lines l({edge(9.998, 0, true), edge(9.999, 0, true), edge(10.5, 0, true)}, {0, 1});
  // WHEN the driver asks for A's latest edge
  // THEN it is the newer of the past two, and nothing was waited for
  EXPECT_DOUBLE_EQ(l.lines->latest(0).value_or(-1.0), 9.999);
  EXPECT_DOUBLE_EQ(l.clock.now(), 10.0);
  for (const double t : l.timeouts_s) EXPECT_EQ(t, 0.0);
}

}  // namespace
}  // namespace twinspin::hw
