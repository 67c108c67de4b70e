// Checked reading of YAML configuration keys: every error names file, line and the full
// key ("filter.theta_dps2_rthz"). Shared by the estimator config and the daemon config.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "fusion/frames.h"
#include "tools/lib/estimator_config.h"  // ConfigError

namespace twinspin::tools::yaml {

/// Throws ConfigError("file:line: key 'key': why").
[[noreturn]] void fail(const std::string& file, const YAML::Node& node, const std::string& key, const std::string& why);

/// A finite number in [lo, hi].
double number(const std::string& file, const YAML::Node& n, const std::string& key, double lo, double hi);
/// An integer in [lo, hi].
long long integer(const std::string& file, const YAML::Node& n, const std::string& key, long long lo, long long hi);
bool boolean(const std::string& file, const YAML::Node& n, const std::string& key);
/// A scalar string (any text).
std::string text(const std::string& file, const YAML::Node& n, const std::string& key);
/// A number (all three the same) or a list of three numbers.
Vec3 vec3(const std::string& file, const YAML::Node& n, const std::string& key, double lo, double hi);
/// One of `allowed`.
std::string choice(const std::string& file, const YAML::Node& n, const std::string& key,
                   const std::vector<std::string>& allowed);

/// Called with the value node and the full key.
using Handler = std::function<void(const YAML::Node&, const std::string& key)>;

/// Dispatches every key of the mapping `map` (whose own key is `prefix`, "" at the top
/// level) to its handler; an unknown key or a non-mapping is an error.
void walk(const std::string& file, const YAML::Node& map, const std::string& prefix,
          const std::map<std::string, Handler>& handlers);

/// Parses YAML text; a syntax error becomes ConfigError("file:line: ...").
YAML::Node load_text(const std::string& yaml_text, const std::string& file);
/// Reads a whole file; ConfigError when it cannot be opened.
std::string read_file(const std::string& path);

}  // namespace twinspin::tools::yaml
