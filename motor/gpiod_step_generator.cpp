#include "motor/gpiod_step_generator.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <ctime>
#include <stdexcept>

#include <fmt/format.h>
#include <gpiod.hpp>
#include <pthread.h>
#include <sched.h>
#include <spdlog/spdlog.h>

namespace twinspin::motor {

namespace {

constexpr std::int64_t kNsPerS = 1000000000LL;

std::int64_t now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * kNsPerS + ts.tv_nsec;
}

void sleep_until_ns(std::int64_t t) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t / kNsPerS);
  ts.tv_nsec = static_cast<long>(t % kNsPerS);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

std::int64_t ns(double s) { return static_cast<std::int64_t>(std::ceil(s * 1e9)); }

}  // namespace

struct GpiodStepGenerator::Lines {
  gpiod::chip chip;
  gpiod::line step, dir, enable;
  GpiodStepLines config;
};

GpiodStepGenerator::GpiodStepGenerator(const GpiodStepLines& lines, StepTiming timing, int rt_priority,
                                       std::shared_ptr<spdlog::logger> log)
    : lines_(std::make_unique<Lines>()), timing_(timing), rt_priority_(rt_priority), log_(std::move(log)) {
  lines_->config = lines;
  try {
    lines_->chip.open(lines.chip, gpiod::chip::OPEN_LOOKUP);
  } catch (const std::exception& e) {
    throw std::runtime_error(fmt::format("gpio chip '{}': cannot open: {}", lines.chip, e.what()));
  }
  auto request = [&](unsigned offset, const char* name, int initial) {
    try {
      gpiod::line l = lines_->chip.get_line(offset);
      l.request({std::string("twinspin-") + name, gpiod::line_request::DIRECTION_OUTPUT, 0}, initial);
      return l;
    } catch (const std::exception& e) {
      throw std::runtime_error(
          fmt::format("gpio {} line {} ({}): cannot request as output: {}", lines.chip, offset, name, e.what()));
    }
  };
  lines_->enable = request(lines.enable, "enable", lines.enable_active_low ? 1 : 0);  // disabled
  lines_->dir = request(lines.dir, "dir", lines.dir_inverted ? 1 : 0);
  lines_->step = request(lines.step, "step", 0);
  thread_ = std::thread([this] { run(); });
}

GpiodStepGenerator::~GpiodStepGenerator() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  lines_->step.set_value(0);
  lines_->enable.set_value(lines_->config.enable_active_low ? 1 : 0);
}

void GpiodStepGenerator::enable(bool on) {
  lines_->enable.set_value(on == !lines_->config.enable_active_low ? 1 : 0);
  if (on && !enabled_) sleep_until_ns(now_ns() + ns(timing_.enable_settle_s));
  enabled_ = on;
}

void GpiodStepGenerator::set_rate(double steps_per_s) {
  rate_ = std::clamp(steps_per_s, -timing_.max_rate_steps_s, timing_.max_rate_steps_s);
}

void GpiodStepGenerator::run() {
  sched_param sp{};
  sp.sched_priority = rt_priority_;
  const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
  realtime_ = rc == 0;
  if (rc != 0 && log_) {
    log_->warn("step generator: SCHED_FIFO {} refused ({}): step timing will jitter with the load", rt_priority_,
               std::strerror(rc));
  }
  constexpr std::int64_t kIdleNs = 1000000;     // re-check the rate every 1 ms when idle
  constexpr std::int64_t kMaxWaitNs = 5000000;  // and at least every 5 ms between slow steps
  const std::int64_t pulse = ns(timing_.min_pulse_s);
  const std::int64_t setup = ns(timing_.dir_setup_s);
  int dir_level = -1;
  std::int64_t last_step = now_ns();
  while (!stop_) {
    const double r = rate_.load();
    if (!enabled_ || r == 0.0) {
      last_step = now_ns();
      sleep_until_ns(last_step + kIdleNs);
      continue;
    }
    const auto period = static_cast<std::int64_t>(1e9 / std::abs(r));
    std::int64_t due = last_step + period;
    const std::int64_t now = now_ns();
    if (due - now > kMaxWaitNs) {  // a slow rate: wake up to see whether it changed
      sleep_until_ns(now + kMaxWaitNs);
      continue;
    }
    const int want_dir = (r > 0.0) != lines_->config.dir_inverted ? 0 : 1;
    if (want_dir != dir_level) {
      lines_->dir.set_value(want_dir);
      dir_level = want_dir;
      due = std::max(due, now_ns() + setup);
    }
    if (now > due + period) {
      overruns_.fetch_add(1, std::memory_order_relaxed);
      due = now;
    }
    sleep_until_ns(due);
    lines_->step.set_value(1);
    sleep_until_ns(due + pulse);
    lines_->step.set_value(0);
    position_.fetch_add(r > 0.0 ? 1 : -1, std::memory_order_relaxed);
    last_step = due;
  }
}

}  // namespace twinspin::motor
