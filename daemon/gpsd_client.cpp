#include "daemon/gpsd_client.h"

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <limits>

#include <gps.h>

#include "daemon/backends.h"

namespace twinspin::daemon {

namespace {

constexpr int kWaitUs = 200'000;  // gps_waiting's timeout: how soon stop() is noticed

double unix_now_s() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

/// gpsd's driver for plain NMEA 0183: no velocity accuracy comes from the receiver; gpsd
/// fills eps from the position errors of two fixes over their interval (about 2 epx / dt:
/// 170 m/s at 5 Hz), a bound on position differences, not the Doppler velocity's error.
constexpr const char* kNmeaDriver = "NMEA0183";

/// libgps leaves a field it did not read as NaN (0 for the time). `eps_is_receivers`:
/// false for the NMEA driver (the speed error is then not taken).
GpsdReport report_of(const gps_data_t& d, bool eps_is_receivers) {
  const gps_fix_t& f = d.fix;
  GpsdReport r;
  r.mode = f.mode;
  r.time_unix_s = f.time.tv_sec == 0 && f.time.tv_nsec == 0
                      ? std::numeric_limits<double>::quiet_NaN()
                      : static_cast<double>(f.time.tv_sec) + 1e-9 * static_cast<double>(f.time.tv_nsec);
  r.lat_deg = f.latitude;
  r.lon_deg = f.longitude;
  r.height_m = f.altHAE;
  r.speed_mps = f.speed;
  r.track_deg = f.track;
  r.climb_mps = f.climb;
  r.vel_n_mps = f.NED.velN;
  r.vel_e_mps = f.NED.velE;
  r.vel_d_mps = f.NED.velD;
  r.eps_mps = eps_is_receivers ? f.eps : std::numeric_limits<double>::quiet_NaN();
  r.epx_m = f.epx;
  r.epy_m = f.epy;
  return r;
}

std::uint8_t fix_mode(int mode) { return mode >= 0 && mode <= 3 ? static_cast<std::uint8_t>(mode) : 0; }

}  // namespace

GpsdClient::GpsdClient(const GpsdOptions& options, std::shared_ptr<spdlog::logger> log)
    : options_(options), log_(std::move(log)) {}

GpsdClient::~GpsdClient() { stop(); }

void GpsdClient::start() {
  thread_ = std::thread([this] { run(); });
}

void GpsdClient::stop() {
  if (!thread_.joinable()) return;
  stop_.store(true);
  thread_.join();
}

GpsdStatus GpsdClient::status() const {
  const std::lock_guard lock(mutex_);
  return status_;
}

void GpsdClient::push_locked(const twinspin_bus_GnssFix& f) {
  if (count_ == kQueue) {  // the fusion thread is behind: the oldest goes
    head_ = (head_ + 1) % kQueue;
    --count_;
    ++status_.queue_drops;
  }
  queue_[(head_ + count_) % kQueue] = f;
  ++count_;
  ++status_.fixes;
}

void GpsdClient::pause(double s) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(s);
  while (!stop_.load() && std::chrono::steady_clock::now() < until) {
    beat_.beat();
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

void GpsdClient::run() {
  log_->info("gpsd: connecting to {}:{}", options_.host, options_.port);
  std::uint64_t failures_in_a_row = 0;
  while (!stop_.load()) {
    beat_.beat();
    if (session()) {
      failures_in_a_row = 0;
    } else if (failures_in_a_row++ == 0) {
      log_->warn("gpsd: no connection to {}:{} ({}); retrying every {:.3g} s", options_.host, options_.port,
                 gps_errstr(errno), options_.reconnect_s);
    }
    if (!stop_.load()) pause(options_.reconnect_s);
  }
}

bool GpsdClient::session() {
  gps_data_t data{};
  if (gps_open(options_.host.c_str(), options_.port.c_str(), &data) != 0) {
    const std::lock_guard lock(mutex_);
    ++status_.connect_failures;
    return false;
  }
  if (gps_stream(&data, WATCH_ENABLE | WATCH_JSON, nullptr) < 0) {
    gps_close(&data);
    const std::lock_guard lock(mutex_);
    ++status_.connect_failures;
    return false;
  }
  {
    const std::lock_guard lock(mutex_);
    status_.connected = true;
    ++status_.connects;
  }
  log_->info("gpsd: connected to {}:{}", options_.host, options_.port);
  GpsdFixMaker maker(options_);  // a new connection: a new epoch count
  std::array<char, 4096> message{};
  std::string why;
  bool nmea_driver = true;  // until gpsd names the device's driver
  std::string driver;
  while (!stop_.load()) {
    beat_.beat();
    errno = 0;  // gps_waiting: false on a timeout (errno 0) and on an error (errno set)
    if (!gps_waiting(&data, kWaitUs)) {
      if (errno != 0 && errno != EINTR && errno != EAGAIN) {
        why = std::strerror(errno);
        break;
      }
      continue;
    }
    errno = 0;
    const int n = gps_read(&data, message.data(), static_cast<int>(message.size()));
    if (n < 0) {
      why = n == -1 && errno == 0 ? "gpsd closed the connection" : gps_errstr(errno);
      break;
    }
    if (n == 0) continue;
    const std::int64_t mono = monotonic_ns();
    const double wall = unix_now_s();
    const bool tpv = std::strstr(message.data(), R"("class":"TPV")") != nullptr;
    if ((data.set & DEVICE_SET) != 0 && data.dev.driver[0] != '\0' && driver != data.dev.driver) {
      driver = data.dev.driver;
      nmea_driver = driver == kNmeaDriver;
      log_->info("gpsd: device {} driver {}: {}", data.dev.path, driver,
                 nmea_driver ? "its speed error (eps) is gpsd's bound from positions, not taken: the velocity sigma "
                               "is estimator.gnss.default_sigma_v_mps"
                             : "the velocity sigma is its speed error (eps) / 2");
    }
    const std::lock_guard lock(mutex_);
    if ((data.set & ERROR_SET) != 0) ++status_.read_errors;
    if ((data.set & SATELLITE_SET) != 0) {
      status_.satellites_used = static_cast<std::uint32_t>(std::max(0, data.satellites_used));
      status_.satellites_visible = static_cast<std::uint32_t>(std::max(0, data.satellites_visible));
    }
    if (!tpv) continue;
    ++status_.reports;
    status_.fix_mode = fix_mode(data.fix.mode);
    const GpsdConversion c = maker.take(report_of(data, !nmea_driver), mono, wall);
    if (c.outcome == GpsdOutcome::kRepeat) continue;
    if (c.outcome != GpsdOutcome::kFix) {
      ++status_.unusable;
      continue;
    }
    status_.receive_time = c.receive_time;
    push_locked(c.fix);
  }
  gps_close(&data);
  {
    const std::lock_guard lock(mutex_);
    status_.connected = false;
    if (!stop_.load()) ++status_.read_errors;
  }
  if (!stop_.load()) log_->warn("gpsd: connection lost ({}); reconnecting", why);
  return true;
}

}  // namespace twinspin::daemon
