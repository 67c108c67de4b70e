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

/// The rig's lines through libgpiod 1.6.
class GpiodOutputs final : public StepOutputs {
 public:
  explicit GpiodOutputs(const GpiodStepLines& lines) {
    try {
      chip_.open(lines.chip, gpiod::chip::OPEN_LOOKUP);
    } catch (const std::exception& e) {
      throw std::runtime_error(fmt::format("gpio chip '{}': cannot open: {}", lines.chip, e.what()));
    }
    auto request = [&](unsigned offset, const char* name, int initial) {
      try {
        gpiod::line l = chip_.get_line(offset);
        l.request({std::string("twinspin-") + name, gpiod::line_request::DIRECTION_OUTPUT, 0}, initial);
        return l;
      } catch (const std::exception& e) {
        throw std::runtime_error(
            fmt::format("gpio {} line {} ({}): cannot request as output: {}", lines.chip, offset, name, e.what()));
      }
    };
    enable_ = request(lines.enable, "enable", lines.enable_active_low ? 1 : 0);  // disabled
    dir_ = request(lines.dir, "dir", lines.dir_inverted ? 1 : 0);
    step_ = request(lines.step, "step", 0);
  }
  void step(int level) override { step_.set_value(level); }
  void dir(int level) override { dir_.set_value(level); }
  void enable(int level) override { enable_.set_value(level); }

 private:
  gpiod::chip chip_;
  gpiod::line step_, dir_, enable_;
};

}  // namespace

GpiodStepGenerator::GpiodStepGenerator(const GpiodStepLines& lines, StepTiming timing, int rt_priority,
                                       std::shared_ptr<spdlog::logger> log)
    : GpiodStepGenerator(std::make_unique<GpiodOutputs>(lines), lines, timing, rt_priority, std::move(log)) {}

GpiodStepGenerator::GpiodStepGenerator(std::unique_ptr<StepOutputs> outputs, const GpiodStepLines& lines,
                                       StepTiming timing, int rt_priority, std::shared_ptr<spdlog::logger> log)
    : out_(std::move(outputs)), lines_(lines), timing_(timing), rt_priority_(rt_priority), log_(std::move(log)) {
  thread_ = std::thread([this] { run(); });
}

GpiodStepGenerator::~GpiodStepGenerator() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  if (failed_) return;  // the thread freed what it could
  try {
    out_->step(0);
    out_->enable(enable_level(false));
  } catch (const std::exception& e) {
    if (log_)
      log_->error("step generator ({} line {}): cannot free the motor: {}", lines_.chip, lines_.enable, e.what());
  }
}

std::string GpiodStepGenerator::fault() const {
  if (!failed_) return {};  // the controller asks every update: no lock while all is well
  const std::lock_guard lock(fault_mutex_);
  return fault_;
}

void GpiodStepGenerator::fail(const std::string& why) {
  rate_ = 0.0;
  {
    const std::lock_guard lock(fault_mutex_);
    fault_ = why;
  }
  failed_ = true;
  try {  // the chip may answer still (one line failed): free the motor
    out_->step(0);
    out_->enable(enable_level(false));
  } catch (const std::exception&) {  // gone: the driver's ENABLE input floats, as the wiring decides
  }
  enabled_ = false;
  if (log_) log_->error("step generator ({}): {}: stopped", lines_.chip, why);
}

void GpiodStepGenerator::enable(bool on) {
  if (failed_) return;
  out_->enable(enable_level(on));
  if (on && !enabled_) sleep_until_ns(now_ns() + ns(timing_.enable_settle_s));
  enabled_ = on;
}

void GpiodStepGenerator::set_rate(double steps_per_s) {
  rate_ = failed_ ? 0.0 : sanitized_rate(steps_per_s, timing_.max_rate_steps_s);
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
  try {
    steps();
  } catch (const std::exception& e) {
    fail(fmt::format("line {} or {} failed: {}", lines_.step, lines_.dir, e.what()));
  }
}

void GpiodStepGenerator::steps() {
  constexpr std::int64_t kIdleNs = 1000000;     // re-check the rate every 1 ms when idle
  constexpr std::int64_t kMaxWaitNs = 5000000;  // and at least every 5 ms between slow steps
  const std::int64_t pulse = ns(timing_.min_pulse_s);
  const std::int64_t setup = ns(timing_.dir_setup_s);
  int dir_level = -1;
  std::int64_t last_step = now_ns();
  while (!stop_) {
    const double r = rate_.load();  // finite: set_rate sanitizes
    if (!enabled_ || r == 0.0) {
      last_step = now_ns();
      sleep_until_ns(last_step + kIdleNs);
      continue;
    }
    const std::int64_t period = step_period_ns(r);
    std::int64_t due = last_step + period;
    const std::int64_t now = now_ns();
    if (due - now > kMaxWaitNs) {  // a slow rate: wake up to see whether it changed
      sleep_until_ns(now + kMaxWaitNs);
      continue;
    }
    const int want_dir = (r > 0.0) != lines_.dir_inverted ? 0 : 1;
    if (want_dir != dir_level) {
      out_->dir(want_dir);
      dir_level = want_dir;
      due = std::max(due, now_ns() + setup);
    }
    if (now > due + period) {
      overruns_.fetch_add(1, std::memory_order_relaxed);
      due = now;
    }
    sleep_until_ns(due);
    out_->step(1);
    sleep_until_ns(due + pulse);
    out_->step(0);
    position_.fetch_add(r > 0.0 ? 1 : -1, std::memory_order_relaxed);
    last_step = due;
  }
}

}  // namespace twinspin::motor
