// MPU6050 register map and scale factors (InvenSense RM-MPU-6000A-00 rev 4.2, register
// map; PS-MPU-6000A-00 rev 3.4, product specification). Shared by the driver and the
// emulator so that both read the same table; the tests check the driver's scaling
// against the datasheet numbers written out by hand, not against this file.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "fusion/units.h"

namespace twinspin::hw::mpu6050 {

// Registers (register map §3).
inline constexpr std::uint8_t kSmplrtDiv = 0x19;    // sample rate = gyro output rate / (1 + div)
inline constexpr std::uint8_t kConfig = 0x1A;       // DLPF_CFG[2:0]
inline constexpr std::uint8_t kGyroConfig = 0x1B;   // FS_SEL[4:3]
inline constexpr std::uint8_t kAccelConfig = 0x1C;  // AFS_SEL[4:3]
inline constexpr std::uint8_t kFifoEn = 0x23;
inline constexpr std::uint8_t kIntPinCfg = 0x37;
inline constexpr std::uint8_t kIntEnable = 0x38;
inline constexpr std::uint8_t kIntStatus = 0x3A;   // cleared on read
inline constexpr std::uint8_t kAccelXoutH = 0x3B;  // 0x3B..0x40 accel, 0x41..0x42 temp, 0x43..0x48 gyro
inline constexpr std::uint8_t kTempOutH = 0x41;
inline constexpr std::uint8_t kGyroXoutH = 0x43;
inline constexpr std::uint8_t kSignalPathReset = 0x68;
inline constexpr std::uint8_t kUserCtrl = 0x6A;
inline constexpr std::uint8_t kPwrMgmt1 = 0x6B;
inline constexpr std::uint8_t kPwrMgmt2 = 0x6C;
inline constexpr std::uint8_t kFifoCountH = 0x72;
inline constexpr std::uint8_t kFifoCountL = 0x73;
inline constexpr std::uint8_t kFifoRW = 0x74;  // burst reads stay on this address
inline constexpr std::uint8_t kWhoAmI = 0x75;

// Bits.
inline constexpr std::uint8_t kFifoEnTemp = 0x80;
inline constexpr std::uint8_t kFifoEnGyro = 0x70;  // XG | YG | ZG
inline constexpr std::uint8_t kFifoEnAccel = 0x08;
inline constexpr std::uint8_t kIntDataReady = 0x01;
inline constexpr std::uint8_t kIntFifoOverflow = 0x10;
inline constexpr std::uint8_t kUserCtrlFifoEnable = 0x40;
inline constexpr std::uint8_t kUserCtrlFifoReset = 0x04;
inline constexpr std::uint8_t kPwrDeviceReset = 0x80;
inline constexpr std::uint8_t kPwrSleep = 0x40;
inline constexpr std::uint8_t kPwrClkPllGyroX = 0x01;
inline constexpr std::uint8_t kIntPinLatchOff = 0x00;  // 50 µs pulse, active high, push-pull

inline constexpr std::uint8_t kWhoAmIGenuine = 0x68;
inline constexpr std::size_t kFifoSize = 1024;  // bytes
/// One FIFO frame with accel, temp and gyro enabled, in register order (register map
/// §4.7: the FIFO is filled in ascending register order): accel xyz, temp, gyro xyz.
inline constexpr std::size_t kFrameBytes = 14;

/// Gyro output rate, Hz: 8 kHz with DLPF_CFG 0 (or 7), 1 kHz otherwise (register map §4.2).
constexpr double gyro_output_rate_hz(int dlpf_cfg) { return dlpf_cfg == 0 || dlpf_cfg == 7 ? 8000.0 : 1000.0; }

/// Gyro group delay of each DLPF_CFG, s (register map §4.3 table; 7 is reserved).
inline constexpr std::array<double, 8> kDlpfGyroDelay = {0.98e-3, 1.9e-3,  2.8e-3,  4.8e-3,
                                                         8.3e-3,  13.4e-3, 18.6e-3, 0.0};

/// Full-scale ranges and sensitivities (product specification §6.1, §6.2).
inline constexpr std::array<int, 4> kGyroRangesDps = {250, 500, 1000, 2000};
inline constexpr std::array<double, 4> kGyroLsbPerDps = {131.0, 65.5, 32.8, 16.4};
inline constexpr std::array<int, 4> kAccelRangesG = {2, 4, 8, 16};
inline constexpr std::array<double, 4> kAccelLsbPerG = {16384.0, 8192.0, 4096.0, 2048.0};

/// Temperature, degC = raw / 340 + 36.53 (register map §4.18).
constexpr double temperature_c(int raw) { return static_cast<double>(raw) / 340.0 + 36.53; }

/// Index of `value` in `table`, or -1.
template <typename T, std::size_t N>
constexpr int index_of(const std::array<T, N>& table, T value) {
  for (std::size_t i = 0; i < N; ++i)
    if (table[i] == value) return static_cast<int>(i);
  return -1;
}

}  // namespace twinspin::hw::mpu6050
