// The tables' modulation laws (MODEL.md §1) from YAML: the `tables:` section of the
// daemon's configuration (config/sim.yaml, config/twinspin.yaml), the one place the law
// comes from — the motor thread drives it, the simulator turns its tables by it and, on
// the rig, the table controllers follow it. hardware.yaml holds the wiring and the limits.
#pragma once

#include <map>
#include <string>

#include "config/yaml_fields.h"
#include "motor/modulation_law.h"

namespace twinspin::config {

/// The law of table A and of table B.
struct TableLaws {
  motor::ModulationLaw a{};
  motor::ModulationLaw b{};
};

/// The keys of one law: law (sine | constant_rate | stopped), amplitude_deg, period_s,
/// phase_deg, rate_dps; degrees converted to rad on load.
std::map<std::string, yaml::Handler> law_keys(const std::string& file, motor::ModulationLaw& law);

/// The `tables:` mapping {a: {...}, b: {...}} that sits under `prefix`, over `base`.
TableLaws parse_tables_node(const YAML::Node& node, const std::string& file, const std::string& prefix,
                            TableLaws base = {});

/// "sine, amplitude 90 deg, period 20 s, phase 0 deg", "constant rate 36 deg/s" or "stopped".
std::string describe(const motor::ModulationLaw& law);

}  // namespace twinspin::config
