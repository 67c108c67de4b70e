#include "sensors/hw/mpu6050_driver.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "fusion/units.h"

namespace twinspin::hw {

using namespace mpu6050;

std::vector<std::uint8_t> default_accepted_who_am_i() { return {kWhoAmIGenuine, 0x70, 0x98}; }

const char* to_string(Mpu6050State s) {
  switch (s) {
    case Mpu6050State::kUninitialised: return "uninitialised";
    case Mpu6050State::kResetting: return "resetting";
    case Mpu6050State::kRunning: return "running";
    case Mpu6050State::kBackoff: return "backoff";
    case Mpu6050State::kLost: return "lost";
  }
  return "?";
}

namespace {

std::int16_t be16(const std::uint8_t* p) { return static_cast<std::int16_t>((p[0] << 8) | p[1]); }

std::string id_list(const std::vector<std::uint8_t>& ids) {
  std::string s;
  for (const auto id : ids) s += fmt::format("{}0x{:02x}", s.empty() ? "" : ", ", id);
  return s;
}

}  // namespace

Mpu6050Driver::Mpu6050Driver(I2cBus& bus, const Clock& clock, Mpu6050Options options,
                             std::shared_ptr<spdlog::logger> log)
    : bus_(bus), time_(clock), opt_(std::move(options)), log_(std::move(log)), clock_(0.01, opt_.clock) {
  auto bad = [&](const std::string& what) { throw std::invalid_argument(fmt::format("{}: {}", opt_.name, what)); };
  if (opt_.dlpf_cfg < 0 || opt_.dlpf_cfg > 6) bad(fmt::format("dlpf_cfg {} is not in 0..6", opt_.dlpf_cfg));
  if (opt_.sample_rate_div < 0 || opt_.sample_rate_div > 255)
    bad(fmt::format("sample_rate_div {} is not in 0..255", opt_.sample_rate_div));
  const int gi = index_of(kGyroRangesDps, opt_.gyro_range_dps);
  const int ai = index_of(kAccelRangesG, opt_.accel_range_g);
  if (gi < 0) bad(fmt::format("gyro range {} deg/s is not one of 250, 500, 1000, 2000", opt_.gyro_range_dps));
  if (ai < 0) bad(fmt::format("accel range {} g is not one of 2, 4, 8, 16", opt_.accel_range_g));
  if (opt_.accepted_who_am_i.empty()) bad("no accepted WHO_AM_I values");
  if (opt_.max_frames_per_read < 1 || opt_.max_frames_per_read > static_cast<int>(kMaxFramesPerRead))
    bad(fmt::format("max_frames_per_read {} is not in 1..{}", opt_.max_frames_per_read, kMaxFramesPerRead));
  if (opt_.max_consecutive_failures < 1) bad("max_consecutive_failures must be at least 1");
  clock_.reset(nominal_period());
  // The registers configure() writes, in the order it writes them, for the read-back.
  config_ = {{{kPwrMgmt1, kPwrClkPllGyroX},
              {kSmplrtDiv, static_cast<std::uint8_t>(opt_.sample_rate_div)},
              {kConfig, static_cast<std::uint8_t>(opt_.dlpf_cfg)},
              {kGyroConfig, static_cast<std::uint8_t>(gi << 3)},
              {kAccelConfig, static_cast<std::uint8_t>(ai << 3)},
              {kFifoEn, static_cast<std::uint8_t>(kFifoEnTemp | kFifoEnGyro | kFifoEnAccel)},
              {kIntEnable, kIntDataReady},
              {kUserCtrl, kUserCtrlFifoEnable}}};
}

double nominal_period_s(const Mpu6050Options& o) { return (1.0 + o.sample_rate_div) / gyro_output_rate_hz(o.dlpf_cfg); }

double Mpu6050Driver::nominal_period() const { return nominal_period_s(opt_); }

double Mpu6050Driver::gyro_lsb_per_rad_s() const {
  return kGyroLsbPerDps[index_of(kGyroRangesDps, opt_.gyro_range_dps)] / kDeg;
}

double Mpu6050Driver::accel_lsb_per_m_s2() const {
  return kAccelLsbPerG[index_of(kAccelRangesG, opt_.accel_range_g)] / kStandardGravity;
}

I2cResult Mpu6050Driver::read_reg(std::uint8_t reg, std::span<std::uint8_t> out) {
  return bus_.read_registers(opt_.address, reg, out);
}

I2cResult Mpu6050Driver::write_reg(std::uint8_t reg, std::uint8_t value) {
  return bus_.write_register(opt_.address, reg, value);
}

void Mpu6050Driver::note(const std::string& msg) {
  health_.last_error = msg;
  if (log_) log_->warn("{}: {}", opt_.name, msg);
}

void Mpu6050Driver::enter_lost(const std::string& why) {
  if (health_.state != Mpu6050State::kLost) {
    ++health_.lost_events;
    if (log_) log_->error("{}: device lost: {}", opt_.name, why);
  }
  health_.last_error = why;
  health_.state = Mpu6050State::kLost;
  retry_at_ = time_.now() + opt_.reinit_interval_s;
  continuity_broken_ = true;
}

void Mpu6050Driver::on_failure(std::uint8_t reg, const char* what, const I2cResult& r) {
  ++health_.bus_errors;
  ++health_.consecutive_failures;
  const std::string msg = describe_i2c_error(bus_, opt_.address, reg, what, r);
  if (health_.state == Mpu6050State::kLost || health_.consecutive_failures >= opt_.max_consecutive_failures) {
    enter_lost(fmt::format("{} ({} consecutive failures)", msg, health_.consecutive_failures));
    return;
  }
  note(msg);
  backoff_ = backoff_ <= 0.0 ? opt_.backoff_initial_s : std::min(2.0 * backoff_, opt_.backoff_max_s);
  retry_at_ = time_.now() + backoff_;
  health_.state = Mpu6050State::kBackoff;
}

bool Mpu6050Driver::start() {
  health_.state = Mpu6050State::kUninitialised;
  return begin_reset();
}

void Mpu6050Driver::reinitialise(const std::string& why) {
  note(why + "; re-initialising");
  ++health_.reinits;
  begin_reset();
}

bool Mpu6050Driver::begin_reset() {
  const bool from_lost = health_.state == Mpu6050State::kLost;
  if (started_once_ && from_lost) ++health_.reinits;
  started_once_ = true;
  init_pending_ = true;
  std::array<std::uint8_t, 1> id{};
  if (const I2cResult r = read_reg(kWhoAmI, id); !r.ok()) {
    if (health_.state == Mpu6050State::kUninitialised) {
      ++health_.bus_errors;
      enter_lost(describe_i2c_error(bus_, opt_.address, kWhoAmI, "probe WHO_AM_I", r));
    } else {
      on_failure(kWhoAmI, "probe WHO_AM_I", r);
    }
    return false;
  }
  health_.who_am_i = id[0];
  if (std::find(opt_.accepted_who_am_i.begin(), opt_.accepted_who_am_i.end(), id[0]) == opt_.accepted_who_am_i.end()) {
    enter_lost(fmt::format("{} address 0x{:02x}: WHO_AM_I 0x{:02x} is not an accepted id ({})", bus_.name(),
                           opt_.address, id[0], id_list(opt_.accepted_who_am_i)));
    return false;
  }
  if (const I2cResult r = write_reg(kPwrMgmt1, kPwrDeviceReset); !r.ok()) {
    on_failure(kPwrMgmt1, "write DEVICE_RESET", r);
    return false;
  }
  health_.state = Mpu6050State::kResetting;
  reset_done_at_ = time_.now() + opt_.reset_wait_s;
  return true;
}

bool Mpu6050Driver::configure() {
  for (const auto& c : config_) {
    if (const I2cResult r = write_reg(c.reg, c.reg == kUserCtrl ? kUserCtrlFifoEnable | kUserCtrlFifoReset : c.value);
        !r.ok()) {
      on_failure(c.reg, "configure", r);
      return false;
    }
  }
  std::array<std::uint8_t, 1> id{};
  if (const I2cResult r = read_reg(kWhoAmI, id); !r.ok()) {
    on_failure(kWhoAmI, "WHO_AM_I after reset", r);
    return false;
  }
  init_pending_ = false;
  fifo_reset_pending_ = false;
  health_.state = Mpu6050State::kRunning;
  health_.consecutive_failures = 0;
  backoff_ = 0.0;
  const double now = time_.now();
  readback_due_ = now + opt_.readback_interval_s;
  last_data_t_ = now;
  clock_.reset(nominal_period());
  continuity_broken_ = true;
  if (log_)
    log_->info("{}: running, WHO_AM_I 0x{:02x}, {:.1f} Hz", opt_.name, health_.who_am_i, 1.0 / nominal_period());
  return true;
}

bool Mpu6050Driver::fifo_reset() {
  if (const I2cResult r = write_reg(kUserCtrl, kUserCtrlFifoEnable | kUserCtrlFifoReset); !r.ok()) {
    fifo_reset_pending_ = true;
    on_failure(kUserCtrl, "FIFO reset", r);
    return false;
  }
  fifo_reset_pending_ = false;
  clock_.break_continuity();
  continuity_broken_ = true;
  last_data_t_ = time_.now();
  return true;
}

bool Mpu6050Driver::check_readback() {
  const ConfigRegister& c = config_[readback_next_];
  readback_next_ = (readback_next_ + 1) % config_.size();
  readback_due_ = time_.now() + opt_.readback_interval_s;
  std::array<std::uint8_t, 1> v{};
  if (const I2cResult r = read_reg(c.reg, v); !r.ok()) {
    on_failure(c.reg, "configuration read-back", r);
    return false;
  }
  if (v[0] != c.value) {
    ++health_.readback_mismatches;
    reinitialise(fmt::format("register 0x{:02x} reads 0x{:02x}, configured 0x{:02x}", c.reg, v[0], c.value));
    return false;
  }
  return true;
}

std::size_t Mpu6050Driver::poll(std::optional<double> data_ready, std::span<ImuSample> out) {
  const double now = time_.now();
  switch (health_.state) {
    case Mpu6050State::kUninitialised: return 0;
    case Mpu6050State::kLost:
      if (now >= retry_at_) begin_reset();
      return 0;
    case Mpu6050State::kResetting:
      if (now >= reset_done_at_) configure();
      return 0;
    case Mpu6050State::kBackoff:
      if (now < retry_at_) return 0;
      if (init_pending_) {
        begin_reset();
        return 0;
      }
      health_.state = Mpu6050State::kRunning;
      break;
    case Mpu6050State::kRunning: break;
  }
  if (now >= readback_due_ && !check_readback()) return 0;
  return read_fifo(data_ready, out);
}

std::size_t Mpu6050Driver::read_fifo(std::optional<double> data_ready, std::span<ImuSample> out) {
  if (fifo_reset_pending_ && !fifo_reset()) return 0;
  std::array<std::uint8_t, 1> status{};
  if (const I2cResult r = read_reg(kIntStatus, status); !r.ok()) {
    on_failure(kIntStatus, "read INT_STATUS", r);
    return 0;
  }
  if ((status[0] & kIntFifoOverflow) != 0) {  // the oldest bytes are gone: frames are misaligned
    ++health_.fifo_overflows;
    note(fmt::format("FIFO overflow ({} so far): FIFO reset", health_.fifo_overflows));
    fifo_reset();
    return 0;
  }
  std::array<std::uint8_t, 2> count_be{};
  if (const I2cResult r = read_reg(kFifoCountH, count_be); !r.ok()) {
    on_failure(kFifoCountH, "read FIFO_COUNT", r);
    return 0;
  }
  const double t_count = time_.now();  // every counted frame was written before this
  const std::size_t count = (static_cast<std::size_t>(count_be[0]) << 8) | count_be[1];
  if (count % kFrameBytes != 0 || count > kFifoSize) {
    ++health_.fifo_resyncs;
    note(fmt::format("FIFO count {} is not a whole number of {}-byte frames: FIFO reset", count, kFrameBytes));
    fifo_reset();
    return 0;
  }
  const std::size_t frames = count / kFrameBytes;
  if (frames == 0) {
    if (t_count - last_data_t_ > opt_.data_timeout_periods * nominal_period()) {
      ++health_.consecutive_failures;
      if (health_.consecutive_failures >= opt_.max_consecutive_failures) {
        enter_lost(fmt::format("no data for {:.3f} s", t_count - last_data_t_));
      } else {
        reinitialise(fmt::format("no data for {:.3f} s", t_count - last_data_t_));
      }
    }
    return 0;
  }
  const std::size_t n = std::min({frames, static_cast<std::size_t>(opt_.max_frames_per_read), out.size()});
  if (n == 0) return 0;
  const std::span<std::uint8_t> bytes(buffer_.data(), n * kFrameBytes);
  if (const I2cResult r = read_reg(kFifoRW, bytes); !r.ok()) {
    fifo_reset_pending_ = true;  // some bytes may have left the FIFO
    on_failure(kFifoRW, "read FIFO", r);
    return 0;
  }
  health_.consecutive_failures = 0;
  backoff_ = 0.0;
  last_data_t_ = t_count;

  const double t_all = clock_.stamp(t_count, static_cast<std::int64_t>(frames), data_ready);
  clock_.unread(static_cast<std::int64_t>(frames - n));
  const double period = clock_.period();
  const double t_newest = t_all - static_cast<double>(frames - n) * period;
  const double delay = opt_.stamp_dlpf_delay ? kDlpfGyroDelay[opt_.dlpf_cfg] : 0.0;
  const double g_lsb = gyro_lsb_per_rad_s();
  const double a_lsb = accel_lsb_per_m_s2();
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* f = buffer_.data() + i * kFrameBytes;
    ImuSample& s = out[i];
    s.t = t_newest - static_cast<double>(n - 1 - i) * period - delay;
    s.dt = period;
    for (std::size_t k = 0; k < 3; ++k) {
      s.acc[static_cast<Eigen::Index>(k)] = be16(f + 2 * k) / a_lsb;
      s.gyro[static_cast<Eigen::Index>(k)] = be16(f + 8 + 2 * k) / g_lsb;
    }
    s.temp_c = temperature_c(be16(f + 6));
    if (continuity_broken_ && sequence_ > 0) {  // samples were lost: skip their numbers
      const double missed = std::round((s.t - last_stamp_) / period) - 1.0;
      if (missed > 0.0) sequence_ += static_cast<std::uint64_t>(missed);
    }
    continuity_broken_ = false;
    s.sequence = sequence_++;
    last_stamp_ = s.t;
  }
  health_.samples += n;
  return n;
}

}  // namespace twinspin::hw
