// twinspin-hwcheck end to end on the emulated rig: all checks pass on a healthy rig; each
// injected fault fails its own items and only those; the hardware that cannot be opened
// and a bad configuration are exit code 2.
#include <string>

#include <gtest/gtest.h>

#include "tests/support/tool_runner.h"

namespace twinspin::testing {
namespace {

class HwCheckTool : public ToolTest {
 protected:
  // The item's "pass" value in the JSON output: 1, 0, or -1 when the item is missing.
  static int item(const std::string& json, const std::string& name) {
    const std::string key = R"("name": ")" + name + R"(", "pass": )";
    const std::size_t p = json.find(key);
    if (p == std::string::npos) return -1;
    return json.compare(p + key.size(), 4, "true") == 0 ? 1 : 0;
  }
};

TEST_F(HwCheckTool, AHealthyEmulatedRigPassesEveryCheck) {
  std::string out, err;
  const std::string cfg = std::string(TWINSPIN_SOURCE_DIR) + "/config/hardware.yaml";
  ASSERT_EQ(run("twinspin-hwcheck", "--emulate --json --config '" + cfg + "'", out, err), 0) << out << err;
  for (const char* name : {"imu_a.probe", "imu_b.probe", "imu_a.data", "imu_b.data", "table_a.encoder_vs_steps",
                           "table_a.index", "table_b.encoder_vs_steps", "table_b.index"})
    EXPECT_EQ(item(out, name), 1) << name << "\n" << out;
  EXPECT_NE(out.find("\"backend\": \"emulated\""), std::string::npos);
}

TEST_F(HwCheckTool, EachFaultFailsItsOwnItems) {
  struct Case {
    const char* fault;
    std::vector<std::string> failing;
  };
  const Case cases[] = {
      {"imu_a_absent", {"imu_a.probe", "imu_a.data"}},
      {"imu_b_wrong_id", {"imu_b.probe", "imu_b.data"}},
      {"table_a_jammed", {"table_a.encoder_vs_steps", "table_a.index"}},
      {"table_b_overload", {"table_b.encoder_vs_steps", "table_b.index"}},
      {"encoder_a_no_index", {"table_a.index"}},
      {"encoder_b_drops", {"table_b.encoder_vs_steps", "table_b.index"}},
  };
  const char* all[] = {"imu_a.probe",
                       "imu_b.probe",
                       "imu_a.data",
                       "imu_b.data",
                       "table_a.encoder_vs_steps",
                       "table_a.index",
                       "table_b.encoder_vs_steps",
                       "table_b.index"};
  for (const Case& c : cases) {
    std::string out, err;
    EXPECT_EQ(run("twinspin-hwcheck", std::string("--emulate --json --emulate-fault ") + c.fault, out, err), 1)
        << c.fault << "\n"
        << out << err;
    for (const char* name : all) {
      const bool should_fail = std::find(c.failing.begin(), c.failing.end(), name) != c.failing.end();
      EXPECT_EQ(item(out, name), should_fail ? 0 : 1) << c.fault << ": " << name << "\n" << out;
    }
  }
}

TEST_F(HwCheckTool, NoHardwareOrABadConfigurationIsExitCodeTwo) {
  std::string out, err;
  // This machine has no /dev/i2c-*: the real rig cannot be opened.
  const std::string cfg = path("hw.yaml");
  {
    std::ofstream f(cfg);
    f << "i2c_bus: /dev/i2c-nonexistent-77\n";
  }
  EXPECT_EQ(run("twinspin-hwcheck", "--config '" + cfg + "'", out, err), 2);
  EXPECT_NE(err.find("/dev/i2c-nonexistent-77"), std::string::npos) << err;
  {
    std::ofstream f(cfg);
    f << "imu_a:\n  dlpf: 3\n";
  }
  EXPECT_EQ(run("twinspin-hwcheck", "--emulate --config '" + cfg + "'", out, err), 2);
  EXPECT_NE(err.find("hw.yaml:2: key 'imu_a.dlpf': unknown key"), std::string::npos) << err;
  EXPECT_EQ(run("twinspin-hwcheck", "--emulate-fault imu_a_absent", out, err), 2) << "faults need --emulate";
  EXPECT_EQ(run("twinspin-hwcheck", "--help", out, err), 0);
  EXPECT_NE(out.find("Exit codes"), std::string::npos);
  EXPECT_NE(out.find("deg/s"), std::string::npos);
}

}  // namespace
}  // namespace twinspin::testing
