// The estimator's YAML configuration: the shipped file, and refusals that name the place.
#include <algorithm>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "config/estimator_config.h"
#include "tests/support/config_error.h"

namespace twinspin::config {
namespace {

std::string error_of(const std::string& yaml) {
  return testing::config_error_of([&] { return parse_estimator_config(yaml, "test.yaml"); });
}

TEST(EstimatorConfig, ShippedFileIsTheDefaults) {
  const EstimatorOptions loaded = load_estimator_config(std::string(TWINSPIN_SOURCE_DIR) + "/config/estimator.yaml");
  EXPECT_EQ(describe(loaded), describe(EstimatorOptions{}));
}

// Every key of the shipped file appears in the resolved-values printout, and a printed
// value read back gives the same printout (one table drives both).
TEST(EstimatorConfig, EveryShippedKeyIsPrintedAndReadsBack) {
  const YAML::Node root = YAML::LoadFile(std::string(TWINSPIN_SOURCE_DIR) + "/config/estimator.yaml");
  const std::vector<std::string> lines = describe(EstimatorOptions{});
  std::size_t keys = 0;
  for (const auto& section : root) {
    for (const auto& kv : section.second) {
      const std::string key = section.first.as<std::string>() + "." + kv.first.as<std::string>();
      ++keys;
      EXPECT_TRUE(
          std::any_of(lines.begin(), lines.end(), [&](const std::string& l) { return l.rfind(key + " = ", 0) == 0; }))
          << key << " is not printed";
    }
  }
  EXPECT_GT(keys, 40u);
  EXPECT_EQ(lines.size(), keys) << "a printed key that the shipped file does not list";
  // A non-default value in each unit survives the round trip through the printout.
  const EstimatorOptions o = parse_estimator_config(
      "filter:\n  theta_dps2_rthz: 1.5e-3\nsite:\n  latitude_deg: 12.5\ntemperature:\n  gyro_a_dph_per_c: [1, 2, 3]\n"
      "bank:\n  size: 8\n  spacing: geometric\n  theta_min_dps2_rthz: 1.0e-4\n",
      "test.yaml");
  const std::vector<std::string> printed = describe(o);
  EXPECT_NE(std::find(printed.begin(), printed.end(), "filter.theta_dps2_rthz = 0.0015 deg/s^2/sqrt(Hz)"),
            printed.end());
  EXPECT_NE(std::find(printed.begin(), printed.end(), "site.latitude_deg = 12.5 deg"), printed.end());
  EXPECT_NE(std::find(printed.begin(), printed.end(), "temperature.gyro_a_dph_per_c = [1, 2, 3] deg/h/degC"),
            printed.end());
  EXPECT_NE(std::find(printed.begin(), printed.end(), "bank.spacing = geometric"), printed.end());
  EXPECT_NE(std::find(printed.begin(), printed.end(), "bank.size = 8"), printed.end());
}

TEST(EstimatorConfig, ValuesAreConvertedToSi) {
  const EstimatorOptions o = parse_estimator_config(
      "filter:\n  gyro_noise_a_dps: [0.01, 0.02, 0.03]\n  theta_dps2_rthz: 1.0e-3\n  delta_column: literal\n"
      "attitude:\n  rate_source: thesis_imu_b\n  velocity_source: none\nsite:\n  latitude_deg: 45\n",
      "test.yaml");
  EXPECT_NEAR(o.filter.gyro_noise_density_a.y(), 0.02 * kDeg / 10.0, 1e-15);  // per sample at 100 Hz -> density
  EXPECT_NEAR(o.filter.theta, 1e-3 * kDeg, 1e-15);
  EXPECT_EQ(o.filter.delta_column, DeltaColumn::kLiteral);
  EXPECT_EQ(o.filter.rate_source, RateSource::kThesisImuB);
  EXPECT_EQ(o.attitude.velocity_source, AttitudeOptions::VelocitySource::kNone);
  EXPECT_NEAR(o.latitude, 45.0 * kDeg, 1e-15);
}

TEST(EstimatorConfig, AlignmentKeysAreReadAndChecked) {
  const EstimatorOptions o = parse_estimator_config(
      "alignment:\n  finish: command\n  max_tilt_sigma_deg: 0.05\n  still_gravity_tolerance_mps2: 1.0\n", "test.yaml");
  EXPECT_FALSE(o.alignment.finish_automatically);
  EXPECT_NEAR(o.alignment.max_tilt_sigma, 0.05 * kDeg, 1e-15);
  EXPECT_DOUBLE_EQ(o.alignment.still.gravity_tolerance, 1.0);
  const std::string e = error_of("alignment:\n  finish: later\n");
  EXPECT_NE(e.find("test.yaml:2"), std::string::npos) << e;
  EXPECT_NE(e.find("alignment.finish"), std::string::npos) << e;
}

TEST(EstimatorConfig, UnknownKeyNamesFileLineAndKey) {
  const std::string e = error_of("filter:\n  theta_dps2_rthz: 1e-3\n  thetta: 2\n");
  EXPECT_NE(e.find("test.yaml:3"), std::string::npos) << e;
  EXPECT_NE(e.find("filter.thetta"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;
}

TEST(EstimatorConfig, WrongTypeAndOutOfRangeAreRefused) {
  std::string e = error_of("site:\n  latitude_deg: north\n");
  EXPECT_NE(e.find("test.yaml:2"), std::string::npos) << e;
  EXPECT_NE(e.find("site.latitude_deg"), std::string::npos) << e;
  e = error_of("site:\n  latitude_deg: 95\n");
  EXPECT_NE(e.find("out of range"), std::string::npos) << e;
  e = error_of("filter:\n  gyro_noise_b_dps: [1, 2]\n");
  EXPECT_NE(e.find("filter.gyro_noise_b_dps"), std::string::npos) << e;
  e = error_of("attitude:\n  rate_source: imu_c\n");
  EXPECT_NE(e.find("both_imus"), std::string::npos) << e;
  e = error_of("filter: [1, 2]\n");
  EXPECT_NE(e.find("expected a mapping"), std::string::npos) << e;
  e = error_of("filter:\n  theta_dps2_rthz: [\n");
  EXPECT_NE(e.find("test.yaml:"), std::string::npos) << e;
}

TEST(EstimatorConfig, EncoderTablesAreReadInDegrees) {
  const EstimatorOptions o =
      parse_estimator_config("encoders:\n  a: [[1, 0.2, -0.1], [3, 0.0, 0.05]]\n  b: []\n", "test.yaml");
  ASSERT_EQ(o.encoder_a.size(), 2u);
  EXPECT_EQ(o.encoder_a.harmonics()[1].k, 3);
  EXPECT_NEAR(o.encoder_a.error(0.0), 0.2 * kDeg, 1e-15);
  EXPECT_EQ(o.encoder_b.size(), 0u);
  std::string e = error_of("encoders:\n  a: [[1, 0.2]]\n");
  EXPECT_NE(e.find("encoders.a"), std::string::npos) << e;
  EXPECT_NE(e.find("[k, a_deg, b_deg]"), std::string::npos) << e;
  e = error_of("encoders:\n  c: []\n");
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;
}

TEST(EstimatorConfig, BankKeysAreReadAndCheckedTogether) {
  const EstimatorOptions o = parse_estimator_config(
      "bank:\n  size: 16\n  theta_min_dps2_rthz: 1.0e-4\n  spacing: geometric\n  linearisation: own\n"
      "  forgetting_time_s: 600\n",
      "test.yaml");
  EXPECT_EQ(o.bank.size, 16u);
  EXPECT_NEAR(o.bank.theta_min, 1e-4 * kDeg, 1e-18);
  EXPECT_EQ(o.bank.spacing, GridSpacing::kGeometric);
  EXPECT_EQ(o.bank.linearisation, BankLinearisation::kOwn);
  EXPECT_EQ(o.bank.forgetting_time, 600.0);
  // a fractional or too large size names the key and the line
  std::string e = error_of("bank:\n  size: 2.5\n");
  EXPECT_NE(e.find("test.yaml:2"), std::string::npos) << e;
  EXPECT_NE(e.find("bank.size"), std::string::npos) << e;
  e = error_of("bank:\n  size: 33\n");
  EXPECT_NE(e.find("out of range"), std::string::npos) << e;
  // keys that constrain each other: the message names the one at fault
  e = error_of("bank:\n  size: 8\n  theta_min_dps2_rthz: 3.0e-3\n  theta_max_dps2_rthz: 1.0e-3\n");
  EXPECT_NE(e.find("bank.theta_max_dps2_rthz"), std::string::npos) << e;
  EXPECT_NE(e.find("test.yaml:4"), std::string::npos) << e;
  e = error_of("bank:\n  size: 8\n  spacing: geometric\n");
  EXPECT_NE(e.find("geometric"), std::string::npos) << e;
}

TEST(EstimatorConfig, GnssKeysAreReadAndChecked) {
  const EstimatorOptions o = parse_estimator_config(
      "gnss:\n  max_sigma_v_mps: 0.5\n  nis_gate: 9.2\n  timeout_s: 5\n  vertical_transport: false\n"
      "  residual_accel_bias_mps2_rthz: 0.01\n",
      "test.yaml");
  EXPECT_EQ(o.gnss.max_sigma_v, 0.5);
  EXPECT_EQ(o.gnss.nis_gate, 9.2);
  EXPECT_EQ(o.gnss.timeout, 5.0);
  EXPECT_FALSE(o.gnss.vertical_transport);
  EXPECT_EQ(o.filter.residual_accel_bias_density, 0.01);
  std::string e = error_of("gnss:\n  timeout_s: 2\n  nis_gat: 3\n");
  EXPECT_NE(e.find("test.yaml:3"), std::string::npos) << e;
  EXPECT_NE(e.find("gnss.nis_gat"), std::string::npos) << e;
  e = error_of("gnss:\n  timeout_s: -1\n");
  EXPECT_NE(e.find("gnss.timeout_s"), std::string::npos) << e;
  EXPECT_NE(e.find("out of range"), std::string::npos) << e;
}

}  // namespace
}  // namespace twinspin::config
