// The estimator's YAML configuration (config/estimator.yaml): every key is checked —
// unknown key, wrong type or out-of-range value raises ConfigError naming file, line and
// key. Degrees and °/s live only here and are converted to SI on load.
#pragma once

#include <string>
#include <vector>

#include "fusion/twin_estimator.h"
#include "tools/lib/yaml_fields.h"  // ConfigError

namespace twinspin::tools {

/// Loads options from a YAML file over the defaults in `base`.
EstimatorOptions load_estimator_config(const std::string& path, const EstimatorOptions& base = {});
/// The same from YAML text (`file` names it in messages).
EstimatorOptions parse_estimator_config(const std::string& yaml_text, const std::string& file,
                                        EstimatorOptions base = {});

/// Every resolved value with its unit, one "key = value unit" line each (for start-up logs).
std::vector<std::string> describe(const EstimatorOptions& o);

}  // namespace twinspin::tools
