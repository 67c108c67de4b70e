// twinspin-eval end to end: exit codes, the JSON output and the messages on bad input.
// Needs the tool built (target twinspin-eval, a dependency of this test); fails when it is not there.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include <gtest/gtest.h>

#include "fusion/state_layout.h"
#include "fusion/units.h"
#include "sensors/csv/estimates_csv.h"
#include "sensors/csv/truth_csv.h"
#include "sensors/csv/truth_yaml.h"
#include "tests/support/tool_runner.h"

namespace twinspin {
namespace {

using twinspin::testing::json_value;
using twinspin::testing::slurp;

class EvalTool : public twinspin::testing::ToolTest {
 protected:
  void SetUp() override {
    ToolTest::SetUp();
    if (HasFatalFailure()) return;
    require_tool("twinspin-eval");
    if (HasFatalFailure()) return;

    // Truth at 10 Hz for 10 s; estimates at 1 Hz with a 1 deg heading error and a
    // 36 deg/h error on eps_b_z, plus one estimates row with no truth row.
    csv::TruthWriter truth(path("r.truth.csv"));
    csv::EstimatesWriter est(path("r.estimates.csv"));
    for (int k = 0; k <= 100; ++k) {
      TruthRow r;
      r.t = 0.1 * k;
      r.euler.heading = 0.5;
      truth.write(r);
      if (k % 10 == 0) {
        Estimate e;
        e.t = r.t;
        e.euler.heading = 0.5 + 1.0 * kDeg;
        e.x[state::kEpsB + 2] = 36.0 * kDph;
        est.write(e);
        if (k == 50) {
          e.t = 5.05;
          est.write(e);
        }
      }
    }
    truth.close();
    est.close();
    csv::write_truth_yaml(path("r.truth.yaml"), TruthConstants{});
  }
  /// Runs twinspin-eval with args; returns its exit code, stdout and stderr in out/err.
  int run(const std::string& args, std::string& out, std::string& err) const {
    return ToolTest::run("twinspin-eval", args, out, err);
  }
};

TEST_F(EvalTool, JsonHasTheNumbers) {
  std::string out, err;
  ASSERT_EQ(run(path("r.estimates.csv") + " " + path("r.truth.csv") + " --truth-yaml " + path("r.truth.yaml") +
                    " --from 2 --json",
                out, err),
            0)
      << err;
  EXPECT_EQ(json_value(out, "matched_rows"), 11.0) << out;
  EXPECT_EQ(json_value(out, "unmatched_rows"), 1.0) << out;
  EXPECT_EQ(json_value(out, "window_rows"), 9.0) << out;  // t = 2 ... 10
  EXPECT_NEAR(json_value(out, "heading_final_err_deg"), 1.0, 1e-9) << out;
  EXPECT_NEAR(json_value(out, "heading_rms_deg"), 1.0, 1e-9) << out;
  EXPECT_NEAR(json_value(out, "eps_b_z_rms_dph"), 36.0, 1e-9) << out;
  EXPECT_NEAR(json_value(out, "eps_a_x_final_err_dph"), 0.0, 1e-12) << out;
  EXPECT_NEAR(json_value(out, "ca_11_final_err_ppm"), 0.0, 1e-12) << out;
  EXPECT_NEAR(json_value(out, "delta_final_err_arcmin"), 0.0, 1e-12) << out;
}

TEST_F(EvalTool, TruthYamlWithTheRealRigErrorsIsAccepted) {
  // A simulation with g-sensitivity and IMU B's time offset writes gs_*, tau_b: the
  // evaluation of the other states is unchanged.
  TruthConstants c;
  c.gs_a = Mat3::Constant(1e-5);
  c.gs_b = Mat3::Constant(-2e-5);
  c.tau_b = 1e-3;
  csv::write_truth_yaml(path("rig.truth.yaml"), c);
  std::string out, err;
  ASSERT_EQ(run(path("r.estimates.csv") + " " + path("r.truth.csv") + " --truth-yaml " + path("rig.truth.yaml") +
                    " --from 2 --json",
                out, err),
            0)
      << err;
  EXPECT_NEAR(json_value(out, "heading_final_err_deg"), 1.0, 1e-9) << out;
  EXPECT_NEAR(json_value(out, "ca_11_final_err_ppm"), 0.0, 1e-12) << out;
}

TEST_F(EvalTool, TableByDefault) {
  std::string out, err;
  ASSERT_EQ(run(path("r.estimates.csv") + " " + path("r.truth.csv"), out, err), 0) << err;
  EXPECT_NE(out.find("heading"), std::string::npos) << out;
  EXPECT_NE(out.find("eps_a_x"), std::string::npos) << out;
  EXPECT_EQ(out.find("ca_11"), std::string::npos) << "no C entries without --truth-yaml";
}

TEST_F(EvalTool, ExitCodes) {
  std::string out, err;
  EXPECT_EQ(run("--help", out, err), 0);
  EXPECT_NE(out.find("deg/h"), std::string::npos) << "--help states the units";
  EXPECT_EQ(run("", out, err), 2);
  EXPECT_EQ(run(path("r.estimates.csv") + " " + path("r.truth.csv") + " --from 100", out, err), 1);
  EXPECT_EQ(run(path("missing.csv") + " " + path("r.truth.csv"), out, err), 2);
  EXPECT_NE(err.find("missing.csv"), std::string::npos) << err;

  // A bad number: the message names file, line and column.
  std::string text = slurp(path("r.truth.csv"));
  std::size_t pos = 0;
  for (int newline = 0; newline < 4; ++newline) pos = text.find('\n', pos) + 1;  // start of line 5
  const std::size_t comma = text.find(',', pos);
  text.replace(comma + 1, text.find(',', comma + 1) - comma - 1, "zz");  // heading of line 5
  std::ofstream(path("bad.truth.csv")) << text;
  EXPECT_EQ(run(path("r.estimates.csv") + " " + path("bad.truth.csv"), out, err), 2);
  EXPECT_NE(err.find("bad.truth.csv:5: column 'heading': not a number: \"zz\""), std::string::npos) << err;
}

}  // namespace
}  // namespace twinspin
