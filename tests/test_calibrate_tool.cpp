// twinspin-calibrate end to end: a simulated calibration run gives encoder tables that
// the estimator config reads back; a run without turning tables is refused with exit 1.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "config/estimator_config.h"
#include "fusion/error_filter_options.h"
#include "tests/support/tool_runner.h"

namespace twinspin {
namespace {

class CalibrateTool : public testing::ToolTest {
 protected:
  void SetUp() override {
    ToolTest::SetUp();
    if (HasFatalFailure()) return;
    for (const char* tool : {"twinspin-sim", "twinspin-calibrate"}) {
      require_tool(tool);
      if (HasFatalFailure()) return;
    }
  }
  void simulate(const std::string& prefix, const std::string& tables) {
    std::string out, err;
    ASSERT_EQ(run("twinspin-sim",
                  "--scenario still --duration 200 --table-a " + tables + " --table-b " + tables +
                      " --encoder-harmonics-deg 1:0.2:-0.05 2:-0.06:0.04 -o " + path(prefix),
                  out, err),
              0)
        << err;
  }
};

TEST_F(CalibrateTool, TablesOfAConstantRateRunAreReadBackByTheConfig) {
  // GIVEN a 200 s still run with both tables at 36 deg/s and a harmonic encoder error
  simulate("cal", "constant");
  ASSERT_FALSE(HasFatalFailure());
  // WHEN it is calibrated
  std::string out, err;
  ASSERT_EQ(run("twinspin-calibrate", "encoders " + path("cal.samples.csv") + " -o " + path("enc.yaml") + " --json",
                out, err),
            0)
      << err;
  EXPECT_NEAR(testing::json_value(out, "revolutions"), 20.0, 0.1) << out;
  // THEN the tables in the file load as the estimator's corrections and match the error
  const EstimatorOptions o = config::load_estimator_config(path("enc.yaml"));
  for (const EncoderCorrection* c : {&o.encoder_a, &o.encoder_b}) {
    ASSERT_EQ(c->size(), 4u);
    for (double phi : {0.0, 0.7, 2.0, -2.5}) {
      const double truth =
          0.2 * std::cos(phi) - 0.05 * std::sin(phi) - 0.06 * std::cos(2 * phi) + 0.04 * std::sin(2 * phi);
      EXPECT_NEAR(c->error(phi) / kDeg, truth, 0.01) << phi;
    }
  }
}

TEST_F(CalibrateTool, StoppedTablesAreRefusedWithTheReason) {
  simulate("still", "stopped");
  ASSERT_FALSE(HasFatalFailure());
  std::string out, err;
  EXPECT_EQ(run("twinspin-calibrate", "encoders " + path("still.samples.csv") + " -o " + path("enc.yaml"), out, err),
            1);
  EXPECT_NE(err.find("turned too little"), std::string::npos) << err;
  EXPECT_EQ(run("twinspin-calibrate", "encoders " + path("missing.csv"), out, err), 2);
}

}  // namespace
}  // namespace twinspin
