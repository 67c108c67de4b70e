// Reproducible random streams for the rig simulator: one engine per noise source.
//
// Each source (gyro noise of IMU A, accel noise of IMU B, the constant-error draws, ...)
// owns a std::mt19937_64 seeded from the run's seed and a fixed per-source salt, so two
// runs with the same seed are bit-identical and changing how much one source draws (or
// its sigma) leaves every other source's numbers unchanged. Normal and uniform variates
// are made here from the raw 64-bit engine output (Box-Muller), not with
// std::normal_distribution, whose algorithm differs between standard libraries.
#pragma once

#include <cstdint>
#include <random>

#include "fusion/frames.h"

namespace twinspin::sim {

/// The noise sources; the enumerator value is the salt mixed into the seed. Never
/// renumber: the salts are what keeps old seeds reproducing old data.
enum class NoiseSource : std::uint64_t {
  kGyroNoiseA = 0x9a1f3c5e00000001ULL,
  kGyroNoiseB = 0x9a1f3c5e00000002ULL,
  kAccelNoiseA = 0x9a1f3c5e00000003ULL,
  kAccelNoiseB = 0x9a1f3c5e00000004ULL,
  kBiasWalkA = 0x9a1f3c5e00000005ULL,
  kBiasWalkB = 0x9a1f3c5e00000006ULL,
  kEncoderA = 0x9a1f3c5e00000007ULL,
  kEncoderB = 0x9a1f3c5e00000008ULL,
  kErrorDraws = 0x9a1f3c5e00000009ULL,
  kProfile = 0x9a1f3c5e0000000aULL,       // the random motion profile's parameters
  kGnss = 0x9a1f3c5e0000000bULL,          // GNSS fix errors, outliers
  kGSensitivity = 0x9a1f3c5e0000000cULL,  // the gyro g-sensitivity matrices G_A, G_B
};

class NormalStream {
 public:
  NormalStream(std::uint64_t seed, NoiseSource source);

  /// Standard normal variate N(0, 1).
  double normal();
  /// Three independent standard normals (x, y, z drawn in that order).
  Vec3 normal3();
  /// Uniform on [0, 1), 53 random bits.
  double uniform();

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace twinspin::sim
