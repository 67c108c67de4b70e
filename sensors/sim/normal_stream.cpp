#include "sensors/sim/normal_stream.h"

#include <cmath>
#include <numbers>

namespace twinspin::sim {

namespace {

std::seed_seq make_seed_seq(std::uint64_t seed, NoiseSource source) {
  const auto salt = static_cast<std::uint64_t>(source);
  return std::seed_seq{static_cast<std::uint32_t>(seed & 0xffffffffULL), static_cast<std::uint32_t>(seed >> 32),
                       static_cast<std::uint32_t>(salt & 0xffffffffULL), static_cast<std::uint32_t>(salt >> 32)};
}

constexpr double kTwoPow53 = 9007199254740992.0;  // 2^53

}  // namespace

NormalStream::NormalStream(std::uint64_t seed, NoiseSource source) {
  std::seed_seq seq = make_seed_seq(seed, source);
  engine_.seed(seq);
}

double NormalStream::uniform() { return static_cast<double>(engine_() >> 11) / kTwoPow53; }

double NormalStream::normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  // Box-Muller; u1 in (0, 1] so the logarithm is finite.
  const double u1 = (static_cast<double>(engine_() >> 11) + 1.0) / kTwoPow53;
  const double u2 = uniform();
  const double r = std::sqrt(-2.0 * std::log(u1));
  const double a = 2.0 * std::numbers::pi * u2;
  spare_ = r * std::sin(a);
  has_spare_ = true;
  return r * std::cos(a);
}

Vec3 NormalStream::normal3() {
  const double x = normal();
  const double y = normal();
  const double z = normal();
  return Vec3(x, y, z);
}

}  // namespace twinspin::sim
