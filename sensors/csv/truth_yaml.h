// *.truth.yaml (DATA-FORMATS.md): the constant true errors of a simulation, keyed by the
// filter's state names (MODEL.md §5).
//
//   ca_RC, cb_RC   C_A, C_B entry at row R, column C (1-based), filter meaning
//                  C = E - M^{-1}; dimensionless
//   delta          assembly angle, rad
//   acc_bias_a_x .. acc_bias_a_z, acc_bias_b_x .. acc_bias_b_z   m/s^2
//   theta          bias random-walk intensity, rad/s^2/sqrt(Hz)
//   gs_a_RC, gs_b_RC  optional (all nine or none): gyro g-sensitivity G_A, G_B of
//                  MODEL.md §11, row R = gyro axis, column C = specific-force axis,
//                  rad/s per m/s^2
//   tau_b          optional: time offset of IMU B at t = 0, s (positive: its data later
//                  than its stamp); tau_b_drift optional with it, s/s
//   forward:       optional map fa_RC, fb_RC: the forward matrices M = (E + dK) C_p_s
//                  (identity when the map is absent)
//
// The keys not marked optional are required (forward's 18 only when forward: is present); unknown keys
// are ignored. Numbers are written with full precision and read back bit-exactly.
#pragma once

#include <string>

#include "sensors/csv/csv_table.h"
#include "sensors/truth_types.h"

namespace twinspin::csv {

/// Error in a YAML file: key() names the key at fault, line() is 1-based.
class YamlError : public FormatError {
 public:
  YamlError(std::string file, std::size_t line, std::string key, std::string message)
      : FormatError(std::move(file), line, std::move(key), std::move(message), "key") {}
  const std::string& key() const noexcept { return field(); }
};

/// Writes the file; YamlError (line 0) when it cannot be written, std::invalid_argument
/// when a value is not finite.
void write_truth_yaml(const std::string& path, const TruthConstants& constants);
/// Reads the file; YamlError naming file, line and key on a missing key, a value that is
/// not a finite number, or a YAML syntax error.
TruthConstants read_truth_yaml(const std::string& path);

}  // namespace twinspin::csv
