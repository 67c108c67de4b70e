#include "daemon/rig_config.h"

#include <filesystem>

#include "config/hardware_config.h"

namespace twinspin::daemon {

void load_rig_hardware(RigConfig& r, const std::string& base_dir) {
  const std::filesystem::path p(r.hardware_file);
  r.hardware_file =
      (p.is_absolute() ? p : std::filesystem::path(base_dir.empty() ? "." : base_dir) / p).lexically_normal().string();
  r.hardware = config::load_hardware_config(r.hardware_file);
}

}  // namespace twinspin::daemon
