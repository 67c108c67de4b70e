#include "config/table_law.h"

#include <numbers>

#include <fmt/format.h>

#include "fusion/units.h"

namespace twinspin::config {

namespace {}  // namespace

std::map<std::string, yaml::Handler> law_keys(const std::string& file, motor::ModulationLaw& law) {
  using yaml::number;
  return {
      {"law",
       [&](auto& n, auto& k) {
         const std::string v = yaml::choice(file, n, k, {"sine", "constant_rate", "stopped"});
         law.kind = v == "sine"            ? motor::ModulationLaw::Kind::kSine
                    : v == "constant_rate" ? motor::ModulationLaw::Kind::kConstantRate
                                           : motor::ModulationLaw::Kind::kStopped;
       }},
      {"amplitude_deg", [&](auto& n, auto& k) { law.amplitude = number(file, n, k, 0.0, 3600.0) * kDeg; }},
      {"period_s", [&](auto& n, auto& k) { law.period = number(file, n, k, 0.1, 3600.0); }},
      {"phase_deg", [&](auto& n, auto& k) { law.phase = number(file, n, k, -360.0, 360.0) * kDeg; }},
      {"rate_dps", [&](auto& n, auto& k) { law.rate = number(file, n, k, -3600.0, 3600.0) * kDeg; }},
  };
}

TableLaws parse_tables_node(const YAML::Node& node, const std::string& file, const std::string& prefix,
                            TableLaws base) {
  const auto a = law_keys(file, base.a), b = law_keys(file, base.b);
  yaml::walk(file, node, prefix,
             {{"a", [&](auto& n, auto& k) { yaml::walk(file, n, k, a); }},
              {"b", [&](auto& n, auto& k) { yaml::walk(file, n, k, b); }}});
  return base;
}

std::string describe(const motor::ModulationLaw& law) {
  switch (law.kind) {
    case motor::ModulationLaw::Kind::kSine:
      return fmt::format("sine, amplitude {:.4g} deg, period {:.4g} s, phase {:.4g} deg", law.amplitude / kDeg,
                         law.period, law.phase / kDeg);
    case motor::ModulationLaw::Kind::kConstantRate: return fmt::format("constant rate {:.6g} deg/s", law.rate / kDeg);
    case motor::ModulationLaw::Kind::kStopped: break;
  }
  return "stopped";
}

}  // namespace twinspin::config
