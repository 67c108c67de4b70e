// The YAML configuration loaders on the same bytes: the daemon's configuration (and the
// listing --check-config prints), the estimator's, the hardware's and the truth
// constants (*.truth.yaml). A loader may only accept the text or refuse it with its
// documented error (ConfigError, csv::FormatError); any other exception, a crash or
// undefined behaviour is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "config/estimator_config.h"
#include "config/hardware_config.h"
#include "daemon/config.h"
#include "sensors/csv/truth_yaml.h"
#include "tests/fuzz/memory_file.h"

using namespace twinspin;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const fuzz::MemoryFile file("fuzz.truth.yaml");
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const daemon::DaemonConfig c = daemon::parse_daemon_config(text, "fuzz.yaml");
    (void)daemon::describe(c);
  } catch (const config::ConfigError&) {
  }
  try {
    (void)config::describe(config::parse_estimator_config(text, "fuzz.yaml"));
  } catch (const config::ConfigError&) {
  }
  try {
    (void)config::describe(config::parse_hardware_config(text, "fuzz.yaml"));
  } catch (const config::ConfigError&) {
  }
  file.write(data, size);
  try {
    (void)csv::read_truth_yaml(file.path());
  } catch (const csv::FormatError&) {
  }
  return 0;
}
