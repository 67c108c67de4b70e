#include "daemon/motor_thread.h"

#include <chrono>
#include <numbers>

#include <fmt/format.h>

#include "fusion/units.h"

namespace twinspin::daemon {

MotorThread::MotorThread(MotorBackend& backend, motor::ModulationLaw law_a, motor::ModulationLaw law_b, double rate_hz,
                         std::shared_ptr<spdlog::logger> log)
    : backend_(backend),
      modulation_a_(law_a),
      modulation_b_(law_b),
      law_a_(law_a),
      law_b_(law_b),
      period_s_(1.0 / rate_hz),
      log_(std::move(log)) {}

void MotorThread::request(const motor::ModulationLaw& a, const motor::ModulationLaw& b) {
  const std::lock_guard lock(request_mutex_);
  request_a_ = a;
  request_b_ = b;
  request_pending_.store(true);
}

void MotorThread::constant_rate(double rate) {
  motor::ModulationLaw law;
  law.kind = motor::ModulationLaw::Kind::kConstantRate;
  law.rate = rate;
  request(law, law);
}

void MotorThread::modulate() { request(modulation_a_, modulation_b_); }

MotorThread::~MotorThread() { stop(); }

void MotorThread::start() {
  thread_ = std::thread([this] { run(); });
}

void MotorThread::stop() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
}

std::string MotorThread::failure() const {
  const std::lock_guard lock(failure_mutex_);
  return failure_;
}

twinspin_bus_MotorHealth MotorThread::health() const {
  twinspin_bus_MotorHealth h{};
  const bool failed = failed_.load();
  h.state = failed               ? std::uint8_t{twinspin_bus_DEVICE_LOST}
            : backend_.running() ? std::uint8_t{twinspin_bus_DEVICE_OK}
                                 : std::uint8_t{twinspin_bus_DEVICE_STOPPED};
  h.faults = backend_.faults();
  h.failure = failed ? twinspin_bus_MOTOR_DRIVER_FAILED : twinspin_bus_MOTOR_NO_FAILURE;
  const MotorCounters c = backend_.counters();
  h.stalls = c.stalls;
  h.missed_steps = c.missed_steps;
  if (!failed && c.stalled) {  // a table stopped by a stall (the backend starts it again)
    h.state = twinspin_bus_DEVICE_DEGRADED;
    h.failure = twinspin_bus_MOTOR_STALLED;
  }
  return h;
}

void MotorThread::fail(const std::string& why) {
  {
    const std::lock_guard lock(failure_mutex_);
    failure_ = why;
  }
  failed_.store(true);
  try {
    backend_.set_running(false);
  } catch (const std::exception& e) {
    log_->error("motor backend: cannot stop the tables either: {}", e.what());
  }
  log_->error("motor backend failed: {}; the tables are stopped and stay so until a restart", why);
}

bool MotorThread::stop_tables(double timeout_s) {
  want_running_.store(false);  // the motor thread applies it within one period
  const auto wait = [&](double s) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(s);
    while (backend_.running() && std::chrono::steady_clock::now() < until)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    return !backend_.running();
  };
  if (wait(timeout_s / 2)) return true;
  try {
    backend_.set_running(false);  // the motor thread did not: tell the backend directly
  } catch (const std::exception& e) {
    log_->error("tables stop: {}", e.what());
    return false;
  }
  return wait(timeout_s / 2);
}

void MotorThread::run() {
  using clock = std::chrono::steady_clock;
  const auto period = std::chrono::duration_cast<clock::duration>(std::chrono::duration<double>(period_s_));
  auto next = clock::now();
  double law_t = 0.0;  // s of running time
  bool running = true;
  while (!stop_.load(std::memory_order_relaxed)) {
    beat_.beat();
    if (!failed_.load(std::memory_order_relaxed)) {
      try {
        cycle(law_t, running);
      } catch (const std::exception& e) {
        fail(e.what());
      }
    }
    next += period;
    std::this_thread::sleep_until(next);
  }
}

void MotorThread::cycle(double& law_t, bool& running) {
  if (std::string f = backend_.fault(); !f.empty()) {
    fail(f);
    return;
  }
  const bool want = want_running_.load(std::memory_order_relaxed);
  if (want != running) {
    backend_.set_running(want);
    log_->info("tables {}", want ? "started" : "stop requested");
    running = want;
  }
  if (request_pending_.load(std::memory_order_relaxed)) {
    // The new law continues from the angles the targets have reached.
    const std::lock_guard lock(request_mutex_);
    const double phi_a = offset_a_ + law_a_.angle(law_t), phi_b = offset_b_ + law_b_.angle(law_t);
    law_a_ = request_a_;
    law_b_ = request_b_;
    offset_a_ = phi_a - law_a_.angle(0.0);
    offset_b_ = phi_b - law_b_.angle(0.0);
    law_t = 0.0;
    request_pending_.store(false);
    backend_.laws_changed(law_a_, law_b_);
    log_->info("table law: {}", law_a_.kind == motor::ModulationLaw::Kind::kConstantRate
                                    ? fmt::format("constant rate {:.4g} deg/s", law_a_.rate / kDeg)
                                    : std::string("modulation"));
  }
  if (running) {
    backend_.drive(offset_a_ + law_a_.angle(law_t), law_a_.rate_at(law_t), offset_b_ + law_b_.angle(law_t),
                   law_b_.rate_at(law_t));
    law_t += period_s_;
  }
}

}  // namespace twinspin::daemon
