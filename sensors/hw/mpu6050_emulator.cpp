#include "sensors/hw/mpu6050_emulator.h"

#include <algorithm>
#include <cerrno>
#include <cmath>

#include "fusion/units.h"

namespace twinspin::hw {

using namespace mpu6050;

Mpu6050Emulator::Mpu6050Emulator(const Clock& clock, Mpu6050EmulatorOptions options, ImuTruthFn truth)
    : clock_(clock), opt_(options), truth_(std::move(truth)), t_created_(clock.now()) {
  reset_registers();
}

void Mpu6050Emulator::reset_registers() {
  regs_.fill(0);
  regs_[kPwrMgmt1] = kPwrSleep;  // power-on value 0x40 (register map §4.28)
  regs_[kWhoAmI] = opt_.who_am_i;
  fifo_head_ = 0;
  fifo_count_ = 0;
  next_sample_t_ = 1e300;
}

void Mpu6050Emulator::power_cycle() {
  reset_registers();
  last_drdy_.reset();
}

bool Mpu6050Emulator::awake() const { return (regs_[kPwrMgmt1] & (kPwrSleep | kPwrDeviceReset)) == 0; }

double Mpu6050Emulator::sample_period() const {
  const int dlpf = regs_[kConfig] & 0x07;
  const double scale = opt_.clock_scale + opt_.clock_drift_per_s * (clock_.now() - t_created_);
  return (1.0 + regs_[kSmplrtDiv]) / gyro_output_rate_hz(dlpf) / scale;
}

double Mpu6050Emulator::sample_time(std::uint64_t index) const {
  if (index >= samples_ || samples_ - index > sample_times_.size()) return std::nan("");
  return sample_times_[index % sample_times_.size()];
}

void Mpu6050Emulator::restart_sampling(double t) { next_sample_t_ = awake() ? t + sample_period() : 1e300; }

void Mpu6050Emulator::catch_up() {
  const double now = clock_.now();
  while (next_sample_t_ <= now) {
    const double t = next_sample_t_;
    generate_sample(t);
    next_sample_t_ = t + sample_period();
  }
}

void Mpu6050Emulator::write_be16(std::uint8_t reg, double value, double lsb_per_unit) {
  const double raw = std::clamp(std::round(value * lsb_per_unit), -32768.0, 32767.0);
  const auto r = static_cast<std::uint16_t>(static_cast<std::int16_t>(raw));
  regs_[reg] = static_cast<std::uint8_t>(r >> 8);
  regs_[reg + 1] = static_cast<std::uint8_t>(r & 0xFF);
}

void Mpu6050Emulator::fifo_push(std::uint8_t b) {
  if (fifo_count_ == kFifoSize) {  // full: the oldest byte is lost (register map §4.16)
    fifo_head_ = (fifo_head_ + 1) % kFifoSize;
    --fifo_count_;
    ++fifo_bytes_lost_;
    regs_[kIntStatus] |= kIntFifoOverflow;
  }
  fifo_[(fifo_head_ + fifo_count_) % kFifoSize] = b;
  ++fifo_count_;
}

void Mpu6050Emulator::overflow_fifo() {
  catch_up();
  const std::uint8_t last = fifo_count_ > 0 ? fifo_[(fifo_head_ + fifo_count_ - 1) % kFifoSize] : 0;
  for (std::size_t i = 0; i <= kFifoSize; ++i) fifo_push(last);
}

void Mpu6050Emulator::generate_sample(double t) {
  const double period = sample_period();
  const int dlpf = regs_[kConfig] & 0x07;
  const double delay = opt_.model_dlpf_delay ? kDlpfGyroDelay[dlpf] : 0.0;
  const ImuTruth truth = truth_(t - period - delay, t - delay);
  const double gyro_lsb = kGyroLsbPerDps[(regs_[kGyroConfig] >> 3) & 3] / kDeg;             // LSB per rad/s
  const double acc_lsb = kAccelLsbPerG[(regs_[kAccelConfig] >> 3) & 3] / kStandardGravity;  // LSB per m/s^2
  for (int i = 0; i < 3; ++i) {
    write_be16(static_cast<std::uint8_t>(kAccelXoutH + 2 * i), truth.acc[i], acc_lsb);
    write_be16(static_cast<std::uint8_t>(kGyroXoutH + 2 * i), truth.gyro[i], gyro_lsb);
  }
  write_be16(kTempOutH, truth.temp_c - 36.53, 340.0);

  if ((regs_[kUserCtrl] & kUserCtrlFifoEnable) != 0) {  // ascending register order (register map §4.7)
    const std::uint8_t en = regs_[kFifoEn];
    if ((en & kFifoEnAccel) != 0) {
      for (int r = 0; r < 6; ++r) fifo_push(regs_[kAccelXoutH + r]);
    }
    if ((en & kFifoEnTemp) != 0) {
      for (int r = 0; r < 2; ++r) fifo_push(regs_[kTempOutH + r]);
    }
    for (int axis = 0; axis < 3; ++axis) {
      if ((en & (0x40 >> axis)) == 0) continue;
      for (int r = 0; r < 2; ++r) fifo_push(regs_[kGyroXoutH + 2 * axis + r]);
    }
  }
  regs_[kIntStatus] |= kIntDataReady;
  if ((regs_[kIntEnable] & kIntDataReady) != 0) last_drdy_ = t;
  sample_times_[samples_ % sample_times_.size()] = t;
  ++samples_;
}

I2cResult Mpu6050Emulator::read(std::uint8_t reg, std::span<std::uint8_t> out) {
  catch_up();
  if (absent_ || clock_.now() < reset_until_) return {I2cStatus::kNack, 0};
  if (fail_next_ > 0) {
    --fail_next_;
    return {fail_status_, 0};
  }
  std::uint8_t r = reg;
  for (auto& b : out) {
    if (r == kFifoRW) {  // the address does not advance on FIFO_R_W
      if (fifo_count_ > 0) {
        fifo_last_read_ = fifo_[fifo_head_];
        fifo_head_ = (fifo_head_ + 1) % kFifoSize;
        --fifo_count_;
      }
      b = fifo_last_read_;  // empty: the last byte again
      continue;
    }
    if (r == kFifoCountH) {
      b = static_cast<std::uint8_t>(fifo_count_ >> 8);
    } else if (r == kFifoCountL) {
      b = static_cast<std::uint8_t>(fifo_count_ & 0xFF);
    } else {
      b = regs_[r & 0x7F];
      if (r == kIntStatus) regs_[kIntStatus] = 0;  // cleared on read
    }
    ++r;
  }
  return {};
}

I2cResult Mpu6050Emulator::write(std::uint8_t reg, std::uint8_t value) {
  catch_up();
  const double now = clock_.now();
  if (absent_ || now < reset_until_) return {I2cStatus::kNack, 0};
  if (fail_next_ > 0) {
    --fail_next_;
    return {fail_status_, 0};
  }
  switch (reg) {
    case kPwrMgmt1:
      if ((value & kPwrDeviceReset) != 0) {
        reset_registers();
        reset_until_ = now + opt_.reset_duration_s;
        return {};
      }
      regs_[reg] = value;
      restart_sampling(now);
      return {};
    case kUserCtrl:
      if ((value & kUserCtrlFifoReset) != 0) {  // self-clearing
        fifo_head_ = 0;
        fifo_count_ = 0;
      }
      regs_[reg] = static_cast<std::uint8_t>(value & ~kUserCtrlFifoReset);
      return {};
    case kSmplrtDiv:
    case kConfig:
      regs_[reg] = value;
      restart_sampling(now);
      return {};
    case kWhoAmI:
    case kIntStatus:
    case kFifoCountH:
    case kFifoCountL: return {};  // read-only
    case kFifoRW: fifo_push(value); return {};
    default: regs_[reg & 0x7F] = value; return {};
  }
}

EmulatedI2cBus::EmulatedI2cBus(VirtualClock& clock, double bit_rate_hz, std::string name)
    : clock_(clock), bit_rate_hz_(bit_rate_hz), name_(std::move(name)) {}

Mpu6050Emulator* EmulatedI2cBus::find(std::uint8_t address) {
  const auto it = devices_.find(address);
  return it == devices_.end() ? nullptr : it->second;
}

I2cResult EmulatedI2cBus::begin(std::uint8_t address, std::size_t bytes, Mpu6050Emulator** dev) {
  ++transfers_;
  if (stuck_) {
    clock_.advance(1e-3);  // the adapter's timeout
    return {I2cStatus::kBusError, ETIMEDOUT};
  }
  clock_.advance(static_cast<double>(bytes * 9) / bit_rate_hz_);
  *dev = find(address);
  if (*dev == nullptr) return {I2cStatus::kNack, ENXIO};
  return {};
}

I2cResult EmulatedI2cBus::read_registers(std::uint8_t address, std::uint8_t reg, std::span<std::uint8_t> out) {
  Mpu6050Emulator* dev = nullptr;
  // address+W, register, repeated start, address+R, data
  if (const I2cResult r = begin(address, 3 + out.size(), &dev); !r.ok()) return r;
  const I2cResult r = dev->read(reg, out);
  return r.ok() ? r : I2cResult{r.status, r.status == I2cStatus::kNack ? ENXIO : EIO};
}

I2cResult EmulatedI2cBus::write_register(std::uint8_t address, std::uint8_t reg, std::uint8_t value) {
  Mpu6050Emulator* dev = nullptr;
  if (const I2cResult r = begin(address, 3, &dev); !r.ok()) return r;
  const I2cResult r = dev->write(reg, value);
  return r.ok() ? r : I2cResult{r.status, r.status == I2cStatus::kNack ? ENXIO : EIO};
}

}  // namespace twinspin::hw
