#include "sensors/hw/iio_imu.h"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include "sensors/hw/edge_events.h"

namespace twinspin::hw {

namespace {

constexpr const char* kChannelNames[] = {"in_accel_x",   "in_accel_y",   "in_accel_z", "in_anglvel_x",
                                         "in_anglvel_y", "in_anglvel_z", "in_temp",    "in_timestamp"};

std::string read_text(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error(fmt::format("{}: cannot read", path));
  std::string s;
  std::getline(f, s);
  return s;
}

double read_number(const std::string& path) {
  const std::string s = read_text(path);
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end == s.c_str()) throw std::runtime_error(fmt::format("{}: not a number: '{}'", path, s));
  return v;
}

void write_text(const std::string& path, const std::string& value) {
  std::ofstream f(path, std::ios::trunc);
  if (!f || !(f << value << '\n') || !f.flush())
    throw std::runtime_error(fmt::format("{}: cannot write '{}'", path, value));
}

bool exists(const std::string& path) { return ::access(path.c_str(), F_OK) == 0; }

}  // namespace

IioImu::IioImu(IioImuOptions options) : opt_(std::move(options)) {}

IioImu::~IioImu() {
  if (fd_ >= 0) ::close(fd_);
}

void IioImu::start() {
  const std::string& d = opt_.sysfs_dir;
  if (exists(d + "/buffer/enable")) write_text(d + "/buffer/enable", "0");  // configurable only while off
  if (exists(d + "/current_timestamp_clock")) write_text(d + "/current_timestamp_clock", "monotonic");
  write_text(d + "/sampling_frequency", std::to_string(opt_.sampling_frequency_hz));
  acc_scale_ = read_number(d + "/in_accel_scale");     // m/s^2 per LSB
  gyro_scale_ = read_number(d + "/in_anglvel_scale");  // rad/s per LSB
  // Layout: enable what is there, then place the channels by index, each aligned to its size.
  std::array<int, kChannels> index{};
  for (int c = 0; c < kChannels; ++c) {
    const std::string base = d + "/scan_elements/" + kChannelNames[c];
    if (!exists(base + "_en")) {
      if (c == kTemp) continue;  // older kernels do not buffer the temperature
      throw std::runtime_error(fmt::format("{}_en: missing (not an inv_mpu6050 device?)", base));
    }
    write_text(base + "_en", "1");
    Channel& ch = ch_[c];
    ch.enabled = true;
    index[c] = static_cast<int>(read_number(base + "_index"));
    const std::string type = read_text(base + "_type");  // e.g. "be:s16/16>>0"
    char endian[3] = {};
    char sign = 0;
    int bits = 0, storage = 0, shift = 0;
    if (std::sscanf(type.c_str(), "%2[bl]e:%c%d/%d>>%d", endian, &sign, &bits, &storage, &shift) != 5 ||
        (storage != 8 && storage != 16 && storage != 32 && storage != 64) || bits > storage)
      throw std::runtime_error(fmt::format("{}_type: cannot read '{}'", base, type));
    ch.big_endian = endian[0] == 'b';
    ch.is_signed = sign == 's';
    ch.bits = bits;
    ch.storage_bytes = storage / 8;
    ch.shift = shift;
  }
  if (ch_[kTemp].enabled) {
    temp_scale_ = read_number(d + "/in_temp_scale");  // milli-degC per LSB
    temp_offset_ = exists(d + "/in_temp_offset") ? read_number(d + "/in_temp_offset") : 0.0;
  }
  std::array<int, kChannels> order{};
  for (int c = 0; c < kChannels; ++c) order[c] = c;
  std::sort(order.begin(), order.end(), [&](int a, int b) { return index[a] < index[b]; });
  std::size_t offset = 0;
  int largest = 1;
  for (int c : order) {
    Channel& ch = ch_[c];
    if (!ch.enabled) continue;
    const auto size = static_cast<std::size_t>(ch.storage_bytes);
    offset = (offset + size - 1) / size * size;
    ch.offset = offset;
    offset += size;
    largest = std::max(largest, ch.storage_bytes);
  }
  record_bytes_ = (offset + largest - 1) / largest * largest;  // records are aligned to the largest element
  if (record_bytes_ > kMaxRecord) throw std::runtime_error(fmt::format("{}: record of {} bytes", d, record_bytes_));
  write_text(d + "/buffer/length", std::to_string(opt_.buffer_length));
  write_text(d + "/buffer/enable", "1");
  fd_ = ::open(opt_.buffer_path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) throw std::runtime_error(fmt::format("{}: cannot open: {}", opt_.buffer_path, std::strerror(errno)));
  buffered_ = 0;
}

void IioImu::stop() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  const std::string enable = opt_.sysfs_dir + "/buffer/enable";
  if (exists(enable)) write_text(enable, "0");
}

double IioImu::raw(const std::uint8_t* record, int c) const {
  const Channel& ch = ch_[c];
  std::uint64_t v = 0;
  const std::uint8_t* p = record + ch.offset;
  for (int i = 0; i < ch.storage_bytes; ++i) {
    const int byte = ch.big_endian ? i : ch.storage_bytes - 1 - i;
    v = (v << 8) | p[byte];
  }
  v >>= ch.shift;
  const std::uint64_t mask = ch.bits >= 64 ? ~0ULL : (1ULL << ch.bits) - 1;
  v &= mask;
  if (ch.is_signed && ch.bits < 64 && (v >> (ch.bits - 1)) != 0)
    return static_cast<double>(static_cast<std::int64_t>(v | ~mask));
  return ch.is_signed ? static_cast<double>(static_cast<std::int64_t>(v)) : static_cast<double>(v);
}

std::int64_t IioImu::timestamp(const std::uint8_t* record) const {
  const Channel& ch = ch_[kTimestamp];
  std::uint64_t v = 0;
  for (int i = 0; i < ch.storage_bytes; ++i) {
    const int byte = ch.big_endian ? i : ch.storage_bytes - 1 - i;
    v = (v << 8) | record[ch.offset + static_cast<std::size_t>(byte)];
  }
  return static_cast<std::int64_t>(v);
}

std::size_t IioImu::poll(std::span<ImuSample> out) {
  if (fd_ < 0 || record_bytes_ == 0) return 0;
  const std::size_t room = std::min(out.size(), buf_.size() / record_bytes_) * record_bytes_;
  if (buffered_ < room) {
    const ssize_t got = ::read(fd_, buf_.data() + buffered_, room - buffered_);
    if (got < 0 && errno != EAGAIN && errno != EINTR) ++health_.read_errors;
    if (got > 0) buffered_ += static_cast<std::size_t>(got);
  }
  const std::size_t records = buffered_ / record_bytes_;
  const double nominal = 1.0 / opt_.sampling_frequency_hz;
  for (std::size_t r = 0; r < records; ++r) {
    const std::uint8_t* rec = buf_.data() + r * record_bytes_;
    ImuSample& s = out[r];
    s.t = seconds(timestamp(rec));
    // The mean covers the time since the previous sample; after a gap (or first) one period.
    const bool gap = sequence_ > 0 && s.t - last_t_ > 1.5 * nominal;
    if (gap) ++health_.gaps;
    s.dt = sequence_ == 0 || gap || s.t <= last_t_ ? nominal : s.t - last_t_;
    for (int k = 0; k < 3; ++k) {
      s.acc[k] = raw(rec, kAccX + k) * acc_scale_;
      s.gyro[k] = raw(rec, kGyroX + k) * gyro_scale_;
    }
    s.temp_c = ch_[kTemp].enabled ? (raw(rec, kTemp) + temp_offset_) * temp_scale_ / 1000.0 : 0.0;
    s.sequence = sequence_++;
    last_t_ = s.t;
  }
  // Keep a partial record for the next read.
  const std::size_t used = records * record_bytes_;
  std::memmove(buf_.data(), buf_.data() + used, buffered_ - used);
  buffered_ -= used;
  health_.samples += records;
  return records;
}

}  // namespace twinspin::hw
