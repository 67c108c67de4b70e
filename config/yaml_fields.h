// Checked reading of YAML configuration files: every value is read through one of these,
// and anything wrong — an unknown key, a wrong type, a value out of range — raises
// ConfigError naming the file, the line and the full key ("imu_a.dlpf_cfg"). Shared by the
// estimator's and the hardware's configuration loaders.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "fusion/encoder_harmonics.h"
#include "fusion/frames.h"

namespace twinspin::config {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace yaml {

[[noreturn]] void fail(const std::string& file, const YAML::Node& node, const std::string& key, const std::string& why);
double number(const std::string& file, const YAML::Node& n, const std::string& key, double lo, double hi);
/// A whole number (decimal, or hexadecimal with 0x) in [lo, hi].
std::int64_t integer(const std::string& file, const YAML::Node& n, const std::string& key, std::int64_t lo,
                     std::int64_t hi);
bool boolean(const std::string& file, const YAML::Node& n, const std::string& key);
Vec3 vec3(const std::string& file, const YAML::Node& n, const std::string& key, double lo, double hi);
std::string choice(const std::string& file, const YAML::Node& n, const std::string& key,
                   const std::vector<std::string>& allowed);
/// A string; empty only when allow_empty.
std::string text(const std::string& file, const YAML::Node& n, const std::string& key, bool allow_empty = false);
/// A list of `size` words (size 0: any length >= 1).
std::vector<std::string> words(const std::string& file, const YAML::Node& n, const std::string& key,
                               std::size_t size = 0);

/// An encoder harmonic table [[k, a_deg, b_deg], ...] (encoder_harmonics.h; at most
/// kMaxEncoderHarmonics, |a|, |b| <= 10 deg), in rad.
std::vector<EncoderHarmonic> harmonic_table(const std::string& file, const YAML::Node& n, const std::string& key);
/// The table as "[[k, a_deg, b_deg], ...]".
std::string harmonics_text(const std::vector<EncoderHarmonic>& hs);

using Handler = std::function<void(const YAML::Node&, const std::string& key)>;
/// Calls the handler of each key of `map` (a mapping), with the full key "prefix.key";
/// an unknown key fails.
void walk(const std::string& file, const YAML::Node& map, const std::string& prefix,
          const std::map<std::string, Handler>& handlers);
/// Parses YAML text; a syntax error fails with file and line.
YAML::Node parse(const std::string& yaml_text, const std::string& file);
/// The content of a file; a file that cannot be opened fails.
std::string read_file(const std::string& path);

}  // namespace yaml
}  // namespace twinspin::config
