#include "tools/lib/state_units.h"

#include "fusion/units.h"

namespace twinspin::tools {

namespace {

bool starts_with(std::string_view s, std::string_view prefix) { return s.substr(0, prefix.size()) == prefix; }

// "ca_RC" / "cb_RC": the diagonal (R == C) is a scale error, the rest misalignments.
bool diagonal_entry(std::string_view name) { return name.size() == 5 && name[3] == name[4]; }

}  // namespace

DisplayUnit display_unit(std::string_view name) {
  constexpr double kPpm = 1e-6;
  if (starts_with(name, "eps_")) return {"deg/h", kDph};
  if (starts_with(name, "ca_") || starts_with(name, "cb_"))
    return diagonal_entry(name) ? DisplayUnit{"ppm", kPpm} : DisplayUnit{"arcmin", kArcmin};
  if (name == "delta" || starts_with(name, "phi_")) return {"arcmin", kArcmin};
  if (starts_with(name, "gs_")) return {"deg/s/g", kDeg / kStandardGravity};
  if (starts_with(name, "tau")) return {"ms", 1e-3};
  return {"SI", 1.0};
}

}  // namespace twinspin::tools
