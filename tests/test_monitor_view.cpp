// twinspinctl monitor's view (tools/ctl/monitor_view.h) from made-up messages: the terminal
// block redraws in place (cursor home, each line erased to its end, the rest of the screen
// cleared) with the states in colour; the plain line has the same numbers and no escape
// sequence. The monitor as a process, on a pipe and on a pseudo-terminal, is in
// test_daemon_bus_monitor.
#include <string>

#include <gtest/gtest.h>

#include "fusion/state_layout.h"
#include "fusion/units.h"
#include "tools/ctl/monitor_view.h"

namespace twinspin {
namespace {

ctl::Latest example() {
  ctl::Latest l;
  twinspin_bus_Attitude a{};
  a.t = 123.456;
  a.mode = twinspin_bus_MODE_AUTONOMOUS;
  a.euler_rad[0] = 12.3456 * kDeg;
  a.euler_rad[1] = -1.5 * kDeg;
  a.euler_rad[2] = 0.25 * kDeg;
  a.sigma_euler_rad[0] = 0.123 * kDeg;
  a.sigma_euler_rad[1] = 0.004 * kDeg;
  a.sigma_euler_rad[2] = 0.005 * kDeg;
  l.attitude = a;
  twinspin_bus_ErrorEstimates e{};
  e.t = 123.456;
  e.x[state::kEpsA + 0] = 11.5 * kDph;
  e.x[state::kEpsB + 2] = -42.25 * kDph;
  e.sigma[state::kEpsA + 0] = 1.5 * kDph;
  e.theta = 6e-4 * kDeg;
  e.sigma_theta = 4e-5 * kDeg;
  e.bank_size = 5;
  e.bank_status = twinspin_bus_BANK_LOCKED;
  l.estimates = e;
  twinspin_bus_Health h{};
  h.t = 123.5;
  h.uptime_s = 130;
  h.imu_a.state = twinspin_bus_DEVICE_OK;
  h.imu_b.state = twinspin_bus_DEVICE_LOST;
  h.encoder_a.state = twinspin_bus_DEVICE_OK;
  h.encoder_b.state = twinspin_bus_DEVICE_DEGRADED;
  h.motor.state = twinspin_bus_DEVICE_OK;
  h.gnss.aided = true;
  h.gnss.received = 17;
  h.gnss.last_fix_age_s = -1.0;
  l.health = h;
  return l;
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(MonitorView, TerminalBlockRedrawsInPlaceWithTheStatesInColour) {
  const std::string s = ctl::monitor_screen({7, "twinspin/"}, example());
  // In place: from the cursor home, every line erased to its end, the rest cleared at the end
  EXPECT_EQ(s.rfind("\033[H", 0), 0U) << "does not start at the cursor home";
  EXPECT_EQ(s.substr(s.size() - 3), "\033[J");
  std::size_t pos = 0, lines = 0;
  while ((pos = s.find('\n', pos)) != std::string::npos) {
    EXPECT_EQ(s.substr(pos - 3, 3), "\033[K") << "line " << lines << " is not erased to its end";
    ++pos;
    ++lines;
  }
  EXPECT_GE(lines, 10U);
  // The header, the mode in green, attitude +- sigma
  EXPECT_TRUE(contains(s, "data domain 7  prefix twinspin/  t 123.500 s  up 130 s")) << s;
  EXPECT_TRUE(contains(s, "\033[32mautonomous\033[0m")) << s;
  EXPECT_TRUE(contains(s, "bank \033[32mlocked\033[0m (5 filters)")) << s;
  EXPECT_TRUE(contains(s, "heading   12.346 ± 0.123  pitch  -1.500 ± 0.004  roll   0.250 ± 0.005 deg")) << s;
  // Health flags: ok green, degraded yellow, lost red
  EXPECT_TRUE(contains(s, "imu_a \033[32mok\033[0m")) << s;
  EXPECT_TRUE(contains(s, "imu_b \033[1;31mlost\033[0m")) << s;
  EXPECT_TRUE(contains(s, "enc_b \033[33mdegraded\033[0m")) << s;
  // Biases in deg/h with sigma, theta, GNSS
  EXPECT_TRUE(contains(s, "[  11.50    0.00    0.00] ± [ 1.50  0.00  0.00] deg/h")) << s;
  EXPECT_TRUE(contains(s, "[   0.00    0.00  -42.25]")) << s;
  EXPECT_TRUE(contains(s, "6.000e-04 ± 4.0e-05 deg/s^2/rtHz")) << s;
  EXPECT_TRUE(contains(s, "\033[32maided\033[0m; fixes 17")) << s;
}

TEST(MonitorView, AlignmentIsYellowAndMissingStreamsAreSaid) {
  ctl::Latest l = example();
  l.attitude->mode = twinspin_bus_MODE_ALIGNMENT;
  l.estimates.reset();
  const std::string s = ctl::monitor_screen({0, "p/"}, l);
  EXPECT_TRUE(contains(s, "\033[33malignment\033[0m")) << s;
  EXPECT_TRUE(contains(s, "estimates  \033[33m(nothing received yet)\033[0m")) << s;
  EXPECT_FALSE(contains(s, "deg/h")) << s;
}

TEST(MonitorView, PlainLineHasTheNumbersAndNoEscapes) {
  const std::string s = ctl::monitor_line(example());
  EXPECT_EQ(s.find('\033'), std::string::npos) << s;
  EXPECT_EQ(s.find('\n'), std::string::npos) << s;
  EXPECT_TRUE(contains(s, "t 123.456 s  mode autonomous  heading   12.346 +- 0.123  pitch  -1.500 +- 0.004")) << s;
  EXPECT_TRUE(contains(s, "health imu_a=ok imu_b=lost enc_a=ok enc_b=degraded motor=ok")) << s;
  EXPECT_TRUE(contains(s, "eps_a [  11.50    0.00    0.00] +- [ 1.50  0.00  0.00] deg/h")) << s;
  EXPECT_TRUE(contains(s, "theta 6.000e-04 +- 4.0e-05 deg/s^2/rtHz  bank locked")) << s;
  EXPECT_TRUE(contains(s, "gnss aided, 17 fixes")) << s;
}

}  // namespace
}  // namespace twinspin
