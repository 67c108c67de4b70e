// The estimator's YAML configuration (config/estimator.yaml): every key is checked —
// unknown key, wrong type or out-of-range value raises ConfigError naming file, line and
// key. Degrees and °/s live only here and are converted to SI on load.
#pragma once

#include <string>
#include <vector>

#include "config/yaml_fields.h"  // ConfigError
#include "fusion/twin_estimator.h"

namespace YAML {
class Node;
}

namespace twinspin::config {

/// Loads options from a YAML file over the defaults in `base`.
EstimatorOptions load_estimator_config(const std::string& path, const EstimatorOptions& base = {});
/// The same from YAML text (`file` names it in messages).
EstimatorOptions parse_estimator_config(const std::string& yaml_text, const std::string& file,
                                        EstimatorOptions base = {});
/// The same from a parsed mapping that sits under `prefix` in a larger file (the
/// daemon's `estimator:` section): messages name keys as "prefix.filter.theta_dps2_rthz".
EstimatorOptions parse_estimator_node(const YAML::Node& root, const std::string& file, const std::string& prefix,
                                      EstimatorOptions base = {});

/// Every resolved value with its unit, one "key = value unit" line each (for start-up logs).
std::vector<std::string> describe(const EstimatorOptions& o);

}  // namespace twinspin::config
