#include "daemon/motor_thread.h"

#include <chrono>

namespace twinspin::daemon {

MotorThread::MotorThread(MotorBackend& backend, motor::ModulationLaw law_a, motor::ModulationLaw law_b, double rate_hz,
                         std::shared_ptr<spdlog::logger> log)
    : backend_(backend), law_a_(law_a), law_b_(law_b), period_s_(1.0 / rate_hz), log_(std::move(log)) {}

MotorThread::~MotorThread() { stop(); }

void MotorThread::start() {
  thread_ = std::thread([this] { run(); });
}

void MotorThread::stop() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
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
  backend_.set_running(false);  // the motor thread did not: tell the backend directly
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
    const bool want = want_running_.load(std::memory_order_relaxed);
    if (want != running) {
      backend_.set_running(want);
      log_->info("tables {}", want ? "started" : "stop requested");
      running = want;
    }
    if (running) {
      backend_.drive(law_a_.angle(law_t), law_a_.rate_at(law_t), law_b_.angle(law_t), law_b_.rate_at(law_t));
      law_t += period_s_;
    }
    next += period;
    std::this_thread::sleep_until(next);
  }
}

}  // namespace twinspin::daemon
