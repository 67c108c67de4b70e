// The message of the ConfigError that a configuration parse throws, for the tests of the
// refusals ("(no error)" when it throws none).
#pragma once

#include <string>

#include "config/yaml_fields.h"

namespace twinspin::testing {

template <class Parse>
std::string config_error_of(Parse&& parse) {
  try {
    (void)parse();
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace twinspin::testing
