#include "config/estimator_config.h"

#include <map>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include "config/field_table.h"
#include "config/yaml_fields.h"
#include "fusion/units.h"

namespace twinspin::config {

namespace {

constexpr double kDps = kDeg;             // °/s -> rad/s
constexpr double kPer100Hz = 1.0 / 10.0;  // sigma per sample at 100 Hz -> density (1/sqrt(100 Hz))

using yaml::fail;

}  // namespace

namespace {

using O = EstimatorOptions;
using fields::boolean;
using fields::choice;
using fields::integer;
using fields::number;
using fields::vec3;
#define TS_GET(member) \
  [](auto& o) -> auto& { return o.member; }

std::string describe_table(const EncoderCorrection& c) { return yaml::harmonics_text(c.harmonics()); }

/// encoders.a / .b: [[k, a_deg, b_deg], ...], the harmonic tables of twinspin-calibrate.
Field<O> encoder_table(std::string key, EncoderCorrection O::*table) {
  return {std::move(key),
          [=](const std::string& file, const YAML::Node& n, const std::string& k, O& o) {
            o.*table = EncoderCorrection(yaml::harmonic_table(file, n, k));
          },
          [=](const O& o) { return describe_table(o.*table) + " [k, deg, deg]"; }};
}

const std::vector<Field<O>>& estimator_fields() {
  static const std::vector<Field<O>> table = {
      vec3<O>("filter.gyro_noise_a_dps", TS_GET(filter.gyro_noise_density_a), 0.0, 10.0, kDps * kPer100Hz,
              "deg/s per sample at 100 Hz"),
      vec3<O>("filter.gyro_noise_b_dps", TS_GET(filter.gyro_noise_density_b), 0.0, 10.0, kDps * kPer100Hz,
              "deg/s per sample at 100 Hz"),
      number<O>("filter.encoder_sigma_deg", TS_GET(filter.encoder_sigma), 0.0, 10.0, kDeg, "deg"),
      {"filter.encoder_counts_per_rev",
       [](const std::string& file, const YAML::Node& n, const std::string& k, O& o) {
         o.filter.encoder_quantum = 2.0 * std::numbers::pi / yaml::number(file, n, k, 1.0, 1e9);
       },
       [](const O& o) { return fmt::format("{:.0f}", 2.0 * std::numbers::pi / o.filter.encoder_quantum); }},
      number<O>("filter.theta_dps2_rthz", TS_GET(filter.theta), 0.0, 1.0, kDps, "deg/s^2/sqrt(Hz)"),
      number<O>("filter.sigma_bias0_dps", TS_GET(filter.sigma_bias0), 1e-9, 100.0, kDps, "deg/s"),
      number<O>("filter.sigma_scale0", TS_GET(filter.sigma_scale0), 1e-9, 1.0),
      number<O>("filter.sigma_misalignment0_deg", TS_GET(filter.sigma_misalignment0), 1e-9, 30.0, kDeg, "deg"),
      number<O>("filter.sigma_delta0_deg", TS_GET(filter.sigma_delta0), 1e-9, 30.0, kDeg, "deg"),
      choice<O>("filter.delta_column", TS_GET(filter.delta_column),
                std::vector<std::pair<std::string, DeltaColumn>>{{"corrected", DeltaColumn::kCorrected},
                                                                 {"literal", DeltaColumn::kLiteral}}),
      boolean<O>("filter.correlated_noise", TS_GET(filter.correlated_noise)),
      // MODEL.md §11: the g-sensitivity and IMU B's time offset states; false: the thesis' 27.
      boolean<O>("filter.rig_errors", TS_GET(filter.rig_errors)),
      number<O>("filter.sigma_g_sensitivity0_dpsg", TS_GET(filter.sigma_g_sensitivity0), 1e-9, 10.0, kDpsPerG,
                "deg/s/g"),
      number<O>("filter.sigma_time_offset0_ms", TS_GET(filter.sigma_time_offset0), 1e-9, 1000.0, 1e-3, "ms"),
      number<O>("filter.smoothing_half_window_s", TS_GET(smoothing_half_window), 0.0, 0.5, 1.0, "s"),
      integer<O>("bank.size", TS_GET(bank.size), 1, kMaxBankSize),
      number<O>("bank.theta_min_dps2_rthz", TS_GET(bank.theta_min), 0.0, 1.0, kDps, "deg/s^2/sqrt(Hz)"),
      number<O>("bank.theta_max_dps2_rthz", TS_GET(bank.theta_max), 0.0, 1.0, kDps, "deg/s^2/sqrt(Hz)"),
      choice<O>("bank.spacing", TS_GET(bank.spacing),
                std::vector<std::pair<std::string, GridSpacing>>{{"uniform", GridSpacing::kUniform},
                                                                 {"geometric", GridSpacing::kGeometric}}),
      choice<O>("bank.linearisation", TS_GET(bank.linearisation),
                std::vector<std::pair<std::string, BankLinearisation>>{{"combined", BankLinearisation::kCombined},
                                                                       {"own", BankLinearisation::kOwn}}),
      number<O>("bank.forgetting_time_s", TS_GET(bank.forgetting_time), 0.0, 1e7, 1.0, "s"),
      number<O>("bank.weight_floor", TS_GET(bank.weight_floor), 0.0, 0.01),
      number<O>("bank.outlier_nis", TS_GET(bank.outlier_nis), 1.0, 1e6),
      number<O>("bank.collapse_time_s", TS_GET(bank.collapse_time), 0.01, 3600.0, 1.0, "s"),
      number<O>("bank.locked_effective_count", TS_GET(bank.locked_effective_count), 1.0, 32.0),
      choice<O>("attitude.rate_source", TS_GET(filter.rate_source),
                std::vector<std::pair<std::string, RateSource>>{{"both_imus", RateSource::kBothImus},
                                                                {"thesis_imu_b", RateSource::kThesisImuB}}),
      boolean<O>("attitude.coning_correction", TS_GET(attitude.coning_correction)),
      choice<O>("attitude.velocity_source", TS_GET(attitude.velocity_source),
                std::vector<std::pair<std::string, AttitudeOptions::VelocitySource>>{
                    {"accelerometers", AttitudeOptions::VelocitySource::kAccelerometers},
                    {"none", AttitudeOptions::VelocitySource::kNone},
                    {"external", AttitudeOptions::VelocitySource::kExternal}}),
      number<O>("attitude.level_duration_s", TS_GET(level_duration), 0.0, 3600.0, 1.0, "s"),
      boolean<O>("attitude.align_accelerometers", TS_GET(align_accelerometers)),
      number<O>("attitude.accel_noise_mps2", TS_GET(accel_noise_100hz), 1e-6, 10.0, 1.0, "m/s^2 per sample at 100 Hz"),
      number<O>("attitude.level_tilt_sigma_deg", TS_GET(level_tilt_sigma), 0.0, 45.0, kDeg, "deg"),
      choice<O>("alignment.finish", TS_GET(alignment.finish_automatically),
                std::vector<std::pair<std::string, bool>>{{"auto", true}, {"command", false}}),
      number<O>("alignment.max_tilt_sigma_deg", TS_GET(alignment.max_tilt_sigma), 1e-6, 45.0, kDeg, "deg"),
      number<O>("alignment.max_accel_bias_sigma_mps2", TS_GET(alignment.max_accel_bias_sigma), 1e-6, 10.0, 1.0,
                "m/s^2"),
      number<O>("alignment.still_window_s", TS_GET(alignment.still.window), 0.1, 20.0, 1.0, "s"),
      number<O>("alignment.still_margin", TS_GET(alignment.still.margin), 1.0, 100.0),
      number<O>("alignment.still_gravity_tolerance_mps2", TS_GET(alignment.still.gravity_tolerance), 1e-3, 5.0, 1.0,
                "m/s^2"),
      // The tilt update from gravity and the Earth-rate update while still (docs/filter.md).
      boolean<O>("gravity.enabled", TS_GET(gravity.enabled)),
      number<O>("gravity.interval_s", TS_GET(gravity.interval), 0.01, 60.0, 1.0, "s"),
      number<O>("gravity.gravity_tolerance_mps2", TS_GET(gravity.gravity_tolerance), 1e-4, 5.0, 1.0, "m/s^2"),
      number<O>("gravity.max_rate_dps", TS_GET(gravity.max_rate), 1e-3, 2000.0, kDeg, "deg/s"),
      number<O>("gravity.rejection_deg", TS_GET(gravity.rejection), 1e-3, 90.0, kDeg, "deg"),
      number<O>("gravity.recovery_period_s", TS_GET(gravity.recovery_period), 0.0, 1e6, 1.0, "s"),
      number<O>("gravity.accel_allowance_mps2", TS_GET(gravity.accel_allowance), 1e-6, 10.0, 1.0, "m/s^2"),
      number<O>("gravity.moving_allowance_mps2", TS_GET(gravity.moving_allowance), 0.0, 10.0, 1.0, "m/s^2"),
      number<O>("gravity.tilt_sigma_floor_deg", TS_GET(gravity.tilt_sigma_floor), 0.0, 45.0, kDeg, "deg"),
      number<O>("gravity.max_attitude_sigma_deg", TS_GET(gravity.max_attitude_sigma), 1e-3, 180.0, kDeg, "deg"),
      number<O>("gravity.nis_gate", TS_GET(gravity.nis_gate), 0.1, 1e9),
      boolean<O>("earth_rate.enabled", TS_GET(earth_rate.enabled)),
      number<O>("earth_rate.nis_gate", TS_GET(earth_rate.nis_gate), 0.1, 1e9),
      number<O>("site.latitude_deg", TS_GET(latitude), -90.0, 90.0, kDeg, "deg", "{:.6g}"),
      number<O>("site.height_m", TS_GET(height), -1000.0, 20000.0, 1.0, "m"),
      number<O>("site.heading_deg", TS_GET(initial_heading), -360.0, 360.0, kDeg, "deg"),
      number<O>("site.heading_sigma_deg", TS_GET(initial_heading_sigma), 0.0, 180.0, kDeg, "deg"),
      encoder_table("encoders.a", &O::encoder_a),
      encoder_table("encoders.b", &O::encoder_b),
      number<O>("temperature.ref_c", TS_GET(temp_ref), -60.0, 120.0, 1.0, "degC"),
      vec3<O>("temperature.gyro_a_dph_per_c", TS_GET(gyro_temp_coeff_a), -1e4, 1e4, kDph, "deg/h/degC"),
      vec3<O>("temperature.gyro_b_dph_per_c", TS_GET(gyro_temp_coeff_b), -1e4, 1e4, kDph, "deg/h/degC"),
      // The GNSS-aided mode (MODEL.md §8): gates, timeout, the velocity-error process noise.
      number<O>("gnss.max_sigma_v_mps", TS_GET(gnss.max_sigma_v), 1e-6, 100.0, 1.0, "m/s"),
      number<O>("gnss.default_sigma_v_mps", TS_GET(gnss.default_sigma_v), 1e-6, 100.0, 1.0, "m/s"),
      number<O>("gnss.nis_gate", TS_GET(gnss.nis_gate), 0.1, 1e9),
      number<O>("gnss.timeout_s", TS_GET(gnss.timeout), 0.01, 3600.0, 1.0, "s"),
      boolean<O>("gnss.vertical_transport", TS_GET(gnss.vertical_transport)),
      number<O>("gnss.accel_noise_mps2_rthz", TS_GET(filter.accel_noise_density), 0.0, 10.0, 1.0, "m/s^2/sqrt(Hz)"),
      number<O>("gnss.residual_accel_bias_mps2_rthz", TS_GET(filter.residual_accel_bias_density), 0.0, 10.0, 1.0,
                "m/s^2/sqrt(Hz)"),
      number<O>("gnss.accel_bias_sigma0_mps2", TS_GET(filter.accel_bias_sigma0), 0.0, 10.0, 1.0, "m/s^2"),
      number<O>("gnss.accel_bias_random_walk_mps2_rs", TS_GET(filter.accel_bias_random_walk), 0.0, 1.0, 1.0,
                "m/s^2/sqrt(s)"),
  };
  return table;
}
#undef TS_GET

/// The bank keys that constrain each other (theta_min < theta_max, ...), checked once the
/// bank section is read; the message points at the key of the option at fault when the
/// file sets it.
void check_bank(const std::string& file, O& o, const YAML::Node& n, const std::string& k) {
  try {
    validate(o.bank);
  } catch (const BankOptionError& e) {
    for (const auto& kv : n) {
      const auto key = kv.first.as<std::string>();
      if (key.rfind(e.option(), 0) == 0) fail(file, kv.first, k + "." + key, e.what());
    }
    fail(file, n, k, e.what());
  }
}

}  // namespace

EstimatorOptions parse_estimator_config(const std::string& yaml_text, const std::string& file, EstimatorOptions base) {
  return parse_estimator_node(yaml::parse(yaml_text, file), file, "", std::move(base));
}

EstimatorOptions parse_estimator_node(const YAML::Node& root, const std::string& file, const std::string& prefix,
                                      EstimatorOptions base) {
  if (root.IsNull()) return base;
  walk_fields(file, root, prefix, estimator_fields(), base, AfterSection<O>{{"bank", check_bank}});
  return base;
}

EstimatorOptions load_estimator_config(const std::string& path, const EstimatorOptions& base) {
  return parse_estimator_config(yaml::read_file(path), path, base);
}

std::vector<std::string> describe(const EstimatorOptions& o) { return describe_fields(estimator_fields(), o); }

}  // namespace twinspin::config
