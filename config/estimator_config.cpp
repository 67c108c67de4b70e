#include "config/estimator_config.h"

#include <map>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include "config/yaml_fields.h"
#include "fusion/units.h"

namespace twinspin::config {

using yaml::boolean;
using yaml::choice;
using yaml::Handler;
using yaml::number;
using yaml::vec3;
using yaml::walk;

namespace {

constexpr double kDps = kDeg;             // °/s -> rad/s
constexpr double kPer100Hz = 1.0 / 10.0;  // sigma per sample at 100 Hz -> density (1/sqrt(100 Hz))

using yaml::fail;
using yaml::integer;

}  // namespace

EstimatorOptions parse_estimator_config(const std::string& yaml_text, const std::string& file, EstimatorOptions base) {
  return parse_estimator_node(yaml::parse(yaml_text, file), file, "", std::move(base));
}

EstimatorOptions parse_estimator_node(const YAML::Node& root, const std::string& file, const std::string& prefix,
                                      EstimatorOptions base) {
  if (root.IsNull()) return base;
  ErrorFilterOptions& f = base.filter;
  const std::map<std::string, Handler> filter = {
      {"gyro_noise_a_dps",
       [&](auto& n, auto& k) { f.gyro_noise_density_a = vec3(file, n, k, 0.0, 10.0) * kDps * kPer100Hz; }},
      {"gyro_noise_b_dps",
       [&](auto& n, auto& k) { f.gyro_noise_density_b = vec3(file, n, k, 0.0, 10.0) * kDps * kPer100Hz; }},
      {"encoder_sigma_deg", [&](auto& n, auto& k) { f.encoder_sigma = number(file, n, k, 0.0, 10.0) * kDeg; }},
      {"encoder_counts_per_rev",
       [&](auto& n, auto& k) { f.encoder_quantum = 2.0 * std::numbers::pi / number(file, n, k, 1.0, 1e9); }},
      {"theta_dps2_rthz", [&](auto& n, auto& k) { f.theta = number(file, n, k, 0.0, 1.0) * kDps; }},
      {"sigma_bias0_dps", [&](auto& n, auto& k) { f.sigma_bias0 = number(file, n, k, 1e-9, 100.0) * kDps; }},
      {"sigma_scale0", [&](auto& n, auto& k) { f.sigma_scale0 = number(file, n, k, 1e-9, 1.0); }},
      {"sigma_misalignment0_deg",
       [&](auto& n, auto& k) { f.sigma_misalignment0 = number(file, n, k, 1e-9, 30.0) * kDeg; }},
      {"sigma_delta0_deg", [&](auto& n, auto& k) { f.sigma_delta0 = number(file, n, k, 1e-9, 30.0) * kDeg; }},
      {"delta_column",
       [&](auto& n, auto& k) {
         f.delta_column = choice(file, n, k, {"corrected", "literal"}) == "literal" ? DeltaColumn::kLiteral
                                                                                    : DeltaColumn::kCorrected;
       }},
      {"correlated_noise", [&](auto& n, auto& k) { f.correlated_noise = boolean(file, n, k); }},
      {"smoothing_half_window_s", [&](auto& n, auto& k) { base.smoothing_half_window = number(file, n, k, 0.0, 0.5); }},
  };
  const std::map<std::string, Handler> attitude = {
      {"rate_source",
       [&](auto& n, auto& k) {
         base.filter.rate_source = choice(file, n, k, {"both_imus", "thesis_imu_b"}) == "both_imus"
                                       ? RateSource::kBothImus
                                       : RateSource::kThesisImuB;
       }},
      {"coning_correction", [&](auto& n, auto& k) { base.attitude.coning_correction = boolean(file, n, k); }},
      {"velocity_source",
       [&](auto& n, auto& k) {
         const std::string v = choice(file, n, k, {"accelerometers", "none", "external"});
         base.attitude.velocity_source = v == "none"       ? AttitudeOptions::VelocitySource::kNone
                                         : v == "external" ? AttitudeOptions::VelocitySource::kExternal
                                                           : AttitudeOptions::VelocitySource::kAccelerometers;
       }},
      {"level_duration_s", [&](auto& n, auto& k) { base.level_duration = number(file, n, k, 0.0, 3600.0); }},
      {"align_accelerometers", [&](auto& n, auto& k) { base.align_accelerometers = boolean(file, n, k); }},
      {"accel_noise_mps2", [&](auto& n, auto& k) { base.accel_noise_100hz = number(file, n, k, 1e-6, 10.0); }},
      {"level_tilt_sigma_deg", [&](auto& n, auto& k) { base.level_tilt_sigma = number(file, n, k, 0.0, 45.0) * kDeg; }},
  };
  const std::map<std::string, Handler> site = {
      {"latitude_deg", [&](auto& n, auto& k) { base.latitude = number(file, n, k, -90.0, 90.0) * kDeg; }},
      {"height_m", [&](auto& n, auto& k) { base.height = number(file, n, k, -1000.0, 20000.0); }},
      {"heading_deg", [&](auto& n, auto& k) { base.initial_heading = number(file, n, k, -360.0, 360.0) * kDeg; }},
      {"heading_sigma_deg",
       [&](auto& n, auto& k) { base.initial_heading_sigma = number(file, n, k, 0.0, 180.0) * kDeg; }},
  };
  // encoders: a: [[k, a_deg, b_deg], ...] — the harmonic tables of twinspin-calibrate.
  auto table = [&](const YAML::Node& n, const std::string& k) {
    return EncoderCorrection(yaml::harmonic_table(file, n, k));
  };
  const std::map<std::string, Handler> temperature = {
      {"ref_c", [&](auto& n, auto& k) { base.temp_ref = number(file, n, k, -60.0, 120.0); }},
      {"gyro_a_dph_per_c", [&](auto& n, auto& k) { base.gyro_temp_coeff_a = vec3(file, n, k, -1e4, 1e4) * kDph; }},
      {"gyro_b_dph_per_c", [&](auto& n, auto& k) { base.gyro_temp_coeff_b = vec3(file, n, k, -1e4, 1e4) * kDph; }},
  };
  const std::map<std::string, Handler> encoders = {
      {"a", [&](auto& n, auto& k) { base.encoder_a = table(n, k); }},
      {"b", [&](auto& n, auto& k) { base.encoder_b = table(n, k); }},
  };
  AlignmentOptions& al = base.alignment;
  const std::map<std::string, Handler> alignment = {
      {"finish",
       [&](auto& n, auto& k) {
         al.finish_automatically = choice(file, n, k, {"auto", "command"}) == "auto";
       }},
      {"max_tilt_sigma_deg", [&](auto& n, auto& k) { al.max_tilt_sigma = number(file, n, k, 1e-6, 45.0) * kDeg; }},
      {"max_accel_bias_sigma_mps2",
       [&](auto& n, auto& k) { al.max_accel_bias_sigma = number(file, n, k, 1e-6, 10.0); }},
      {"still_window_s", [&](auto& n, auto& k) { al.still.window = number(file, n, k, 0.1, 20.0); }},
      {"still_margin", [&](auto& n, auto& k) { al.still.margin = number(file, n, k, 1.0, 100.0); }},
      {"still_gravity_tolerance_mps2",
       [&](auto& n, auto& k) { al.still.gravity_tolerance = number(file, n, k, 1e-3, 5.0); }},
  };
  BankOptions& b = base.bank;
  const std::map<std::string, Handler> bank = {
      {"size", [&](auto& n, auto& k) { b.size = static_cast<std::size_t>(integer(file, n, k, 1, kMaxBankSize)); }},
      {"theta_min_dps2_rthz", [&](auto& n, auto& k) { b.theta_min = number(file, n, k, 0.0, 1.0) * kDps; }},
      {"theta_max_dps2_rthz", [&](auto& n, auto& k) { b.theta_max = number(file, n, k, 0.0, 1.0) * kDps; }},
      {"spacing",
       [&](auto& n, auto& k) {
         b.spacing = choice(file, n, k, {"uniform", "geometric"}) == "geometric" ? GridSpacing::kGeometric
                                                                                 : GridSpacing::kUniform;
       }},
      {"linearisation",
       [&](auto& n, auto& k) {
         b.linearisation =
             choice(file, n, k, {"combined", "own"}) == "own" ? BankLinearisation::kOwn : BankLinearisation::kCombined;
       }},
      {"forgetting_time_s", [&](auto& n, auto& k) { b.forgetting_time = number(file, n, k, 0.0, 1e7); }},
      {"weight_floor", [&](auto& n, auto& k) { b.weight_floor = number(file, n, k, 0.0, 0.01); }},
      {"outlier_nis", [&](auto& n, auto& k) { b.outlier_nis = number(file, n, k, 1.0, 1e6); }},
      {"collapse_time_s", [&](auto& n, auto& k) { b.collapse_time = number(file, n, k, 0.01, 3600.0); }},
      {"locked_effective_count", [&](auto& n, auto& k) { b.locked_effective_count = number(file, n, k, 1.0, 32.0); }},
  };
  // The GNSS-aided mode (MODEL.md §8): gates, timeout, the velocity-error process noise.
  GnssOptions& g = base.gnss;
  const std::map<std::string, Handler> gnss = {
      {"max_sigma_v_mps", [&](auto& n, auto& k) { g.max_sigma_v = number(file, n, k, 1e-6, 100.0); }},
      {"default_sigma_v_mps", [&](auto& n, auto& k) { g.default_sigma_v = number(file, n, k, 1e-6, 100.0); }},
      {"nis_gate", [&](auto& n, auto& k) { g.nis_gate = number(file, n, k, 0.1, 1e9); }},
      {"timeout_s", [&](auto& n, auto& k) { g.timeout = number(file, n, k, 0.01, 3600.0); }},
      {"vertical_transport", [&](auto& n, auto& k) { g.vertical_transport = boolean(file, n, k); }},
      {"accel_noise_mps2_rthz", [&](auto& n, auto& k) { f.accel_noise_density = number(file, n, k, 0.0, 10.0); }},
      {"residual_accel_bias_mps2_rthz",
       [&](auto& n, auto& k) { f.residual_accel_bias_density = number(file, n, k, 0.0, 10.0); }},
      {"accel_bias_sigma0_mps2", [&](auto& n, auto& k) { f.accel_bias_sigma0 = number(file, n, k, 0.0, 10.0); }},
      {"accel_bias_random_walk_mps2_rs",
       [&](auto& n, auto& k) { f.accel_bias_random_walk = number(file, n, k, 0.0, 1.0); }},
  };
  walk(file, root, prefix,
       {{"filter", [&](auto& n, auto& k) { walk(file, n, k, filter); }},
        {"bank",
         [&](const YAML::Node& n, const std::string& k) {
           walk(file, n, k, bank);
           try {
             validate(b);  // the keys that constrain each other (theta_min < theta_max, ...)
           } catch (const BankOptionError& e) {
             // Point at the key of the option at fault when the file sets it.
             for (const auto& kv : n) {
               const auto key = kv.first.as<std::string>();
               if (key.rfind(e.option(), 0) == 0) fail(file, kv.first, k + "." + key, e.what());
             }
             fail(file, n, k, e.what());
           }
         }},
        {"attitude", [&](auto& n, auto& k) { walk(file, n, k, attitude); }},
        {"alignment", [&](auto& n, auto& k) { walk(file, n, k, alignment); }},
        {"site", [&](auto& n, auto& k) { walk(file, n, k, site); }},
        {"encoders", [&](auto& n, auto& k) { walk(file, n, k, encoders); }},
        {"temperature", [&](auto& n, auto& k) { walk(file, n, k, temperature); }},
        {"gnss", [&](auto& n, auto& k) { walk(file, n, k, gnss); }}});
  return base;
}

EstimatorOptions load_estimator_config(const std::string& path, const EstimatorOptions& base) {
  return parse_estimator_config(yaml::read_file(path), path, base);
}

namespace {

std::string describe_table(const EncoderCorrection& c) { return yaml::harmonics_text(c.harmonics()); }

}  // namespace

std::vector<std::string> describe(const EstimatorOptions& o) {
  const ErrorFilterOptions& f = o.filter;
  auto dps100 = [](const Vec3& d) { return d / kDps / kPer100Hz; };
  const Vec3 na = dps100(f.gyro_noise_density_a), nb = dps100(f.gyro_noise_density_b);
  return {
      fmt::format("filter.gyro_noise_a_dps = [{:.4g}, {:.4g}, {:.4g}] deg/s per sample at 100 Hz", na.x(), na.y(),
                  na.z()),
      fmt::format("filter.gyro_noise_b_dps = [{:.4g}, {:.4g}, {:.4g}] deg/s per sample at 100 Hz", nb.x(), nb.y(),
                  nb.z()),
      fmt::format("filter.encoder_sigma_deg = {:.4g} deg", f.encoder_sigma / kDeg),
      fmt::format("filter.encoder_counts_per_rev = {:.0f}", 2.0 * std::numbers::pi / f.encoder_quantum),
      fmt::format("filter.theta_dps2_rthz = {:.4g} deg/s^2/sqrt(Hz)", f.theta / kDps),
      fmt::format("filter.sigma_bias0_dps = {:.4g} deg/s", f.sigma_bias0 / kDps),
      fmt::format("filter.sigma_scale0 = {:.4g}", f.sigma_scale0),
      fmt::format("filter.sigma_misalignment0_deg = {:.4g} deg", f.sigma_misalignment0 / kDeg),
      fmt::format("filter.sigma_delta0_deg = {:.4g} deg", f.sigma_delta0 / kDeg),
      fmt::format("filter.delta_column = {}", f.delta_column == DeltaColumn::kLiteral ? "literal" : "corrected"),
      fmt::format("filter.correlated_noise = {}", f.correlated_noise),
      fmt::format("filter.smoothing_half_window_s = {:.4g} s", o.smoothing_half_window),
      fmt::format("bank.size = {}", o.bank.size),
      fmt::format("bank.theta_min_dps2_rthz = {:.4g} deg/s^2/sqrt(Hz)", o.bank.theta_min / kDps),
      fmt::format("bank.theta_max_dps2_rthz = {:.4g} deg/s^2/sqrt(Hz)", o.bank.theta_max / kDps),
      fmt::format("bank.spacing = {}", o.bank.spacing == GridSpacing::kGeometric ? "geometric" : "uniform"),
      fmt::format("bank.linearisation = {}", o.bank.linearisation == BankLinearisation::kOwn ? "own" : "combined"),
      fmt::format("bank.forgetting_time_s = {:.4g} s", o.bank.forgetting_time),
      fmt::format("bank.weight_floor = {:.4g}", o.bank.weight_floor),
      fmt::format("bank.outlier_nis = {:.4g}", o.bank.outlier_nis),
      fmt::format("bank.collapse_time_s = {:.4g} s", o.bank.collapse_time),
      fmt::format("bank.locked_effective_count = {:.4g}", o.bank.locked_effective_count),
      fmt::format("attitude.rate_source = {}",
                  o.filter.rate_source == RateSource::kBothImus ? "both_imus" : "thesis_imu_b"),
      fmt::format("attitude.coning_correction = {}", o.attitude.coning_correction),
      fmt::format("attitude.velocity_source = {}",
                  o.attitude.velocity_source == AttitudeOptions::VelocitySource::kNone       ? "none"
                  : o.attitude.velocity_source == AttitudeOptions::VelocitySource::kExternal ? "external"
                                                                                             : "accelerometers"),
      fmt::format("attitude.level_duration_s = {:.4g} s", o.level_duration),
      fmt::format("attitude.align_accelerometers = {}", o.align_accelerometers),
      fmt::format("attitude.accel_noise_mps2 = {:.4g} m/s^2 per sample at 100 Hz", o.accel_noise_100hz),
      fmt::format("attitude.level_tilt_sigma_deg = {:.4g} deg", o.level_tilt_sigma / kDeg),
      fmt::format("alignment.finish = {}", o.alignment.finish_automatically ? "auto" : "command"),
      fmt::format("alignment.max_tilt_sigma_deg = {:.4g} deg", o.alignment.max_tilt_sigma / kDeg),
      fmt::format("alignment.max_accel_bias_sigma_mps2 = {:.4g} m/s^2", o.alignment.max_accel_bias_sigma),
      fmt::format("alignment.still_window_s = {:.4g} s", o.alignment.still.window),
      fmt::format("alignment.still_margin = {:.4g}", o.alignment.still.margin),
      fmt::format("alignment.still_gravity_tolerance_mps2 = {:.4g} m/s^2", o.alignment.still.gravity_tolerance),
      fmt::format("site.latitude_deg = {:.6g} deg", o.latitude / kDeg),
      fmt::format("site.height_m = {:.4g} m", o.height),
      fmt::format("site.heading_deg = {:.4g} deg", o.initial_heading / kDeg),
      fmt::format("site.heading_sigma_deg = {:.4g} deg", o.initial_heading_sigma / kDeg),
      fmt::format("encoders.a = {} [k, deg, deg]", describe_table(o.encoder_a)),
      fmt::format("encoders.b = {} [k, deg, deg]", describe_table(o.encoder_b)),
      fmt::format("temperature.ref_c = {:.4g} degC", o.temp_ref),
      fmt::format("temperature.gyro_a_dph_per_c = [{:.4g}, {:.4g}, {:.4g}] deg/h/degC", o.gyro_temp_coeff_a.x() / kDph,
                  o.gyro_temp_coeff_a.y() / kDph, o.gyro_temp_coeff_a.z() / kDph),
      fmt::format("temperature.gyro_b_dph_per_c = [{:.4g}, {:.4g}, {:.4g}] deg/h/degC", o.gyro_temp_coeff_b.x() / kDph,
                  o.gyro_temp_coeff_b.y() / kDph, o.gyro_temp_coeff_b.z() / kDph),
      fmt::format("gnss.max_sigma_v_mps = {:.4g} m/s", o.gnss.max_sigma_v),
      fmt::format("gnss.default_sigma_v_mps = {:.4g} m/s", o.gnss.default_sigma_v),
      fmt::format("gnss.nis_gate = {:.4g}", o.gnss.nis_gate),
      fmt::format("gnss.timeout_s = {:.4g} s", o.gnss.timeout),
      fmt::format("gnss.vertical_transport = {}", o.gnss.vertical_transport),
      fmt::format("gnss.accel_noise_mps2_rthz = {:.4g} m/s^2/sqrt(Hz)", f.accel_noise_density),
      fmt::format("gnss.residual_accel_bias_mps2_rthz = {:.4g} m/s^2/sqrt(Hz)", f.residual_accel_bias_density),
      fmt::format("gnss.accel_bias_sigma0_mps2 = {:.4g} m/s^2", f.accel_bias_sigma0),
      fmt::format("gnss.accel_bias_random_walk_mps2_rs = {:.4g} m/s^2/sqrt(s)", f.accel_bias_random_walk),
  };
}

}  // namespace twinspin::config
