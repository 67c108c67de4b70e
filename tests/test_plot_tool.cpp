// twinspin-plot end to end: a short simulated run replayed through a bank of 3, drawn with
// and without the truth; the PNG's header, size and the panel list (--json), and exit code 2
// with file, line and column on bad input. Needs twinspin-sim, twinspin-replay and Debian's
// python3-numpy and python3-matplotlib (tools/install-deps.sh); a few seconds in Release.
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/support/tool_runner.h"

namespace twinspin {
namespace {

using twinspin::testing::lines_of;
using twinspin::testing::slurp;

/// The strings of the JSON array "key": [...] (flat strings without escapes, as the tool writes).
std::vector<std::string> json_strings(const std::string& json, const std::string& key) {
  std::vector<std::string> out;
  std::size_t pos = json.find("\"" + key + "\": [");
  if (pos == std::string::npos) return out;
  const std::size_t end = json.find(']', pos);
  pos = json.find('[', pos);
  for (;;) {
    const std::size_t open = json.find('"', pos + 1);
    if (open == std::string::npos || open > end) return out;
    const std::size_t close = json.find('"', open + 1);
    out.push_back(json.substr(open + 1, close - open - 1));
    pos = close;
  }
}

std::uint32_t big_endian_u32(const std::string& bytes, std::size_t at) {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < 4; ++i) v = (v << 8U) | static_cast<unsigned char>(bytes[at + i]);
  return v;
}

struct PngSize {
  std::uint32_t width = 0, height = 0;
};

/// The image size from the IHDR chunk; a test failure when the bytes are not a PNG.
PngSize png_size(const std::string& bytes) {
  const std::string signature("\x89PNG\r\n\x1a\n", 8);
  EXPECT_GE(bytes.size(), 24U);
  if (bytes.size() < 24) return {};
  EXPECT_EQ(bytes.substr(0, 8), signature) << "not a PNG signature";
  EXPECT_EQ(bytes.substr(12, 4), "IHDR") << "the first chunk is not IHDR";
  return {big_endian_u32(bytes, 16), big_endian_u32(bytes, 20)};
}

constexpr int kDpi = 40;  // small images: the test checks the layout, not the looks

class PlotTool : public twinspin::testing::ToolTest {
 protected:
  void SetUp() override {
    ToolTest::SetUp();
    if (HasFatalFailure()) return;
    for (const char* tool : {"twinspin-sim", "twinspin-replay", "twinspin-plot"}) {
      require_tool(tool);
      if (HasFatalFailure()) return;
    }
    std::string out, err;
    ASSERT_EQ(run("twinspin-sim", "--scenario paper --duration 90 --rate 100 --seed 3 -o " + path("p"), out, err), 0)
        << err;
    ASSERT_EQ(run("twinspin-replay", path("p.samples.csv") + " -o " + path("p.est.csv") + " --bank 3 --decimate 10",
                  out, err),
              0)
        << err;
  }

  /// twinspin-plot with args; its exit code, stdout in out_, stderr in err_.
  int plot(const std::string& args) {
    return run("twinspin-plot", args + " --dpi " + std::to_string(kDpi), out_, err_);
  }

  /// A copy of the estimates file with data line `row` (1-based, after the header), column
  /// `column` (1-based) replaced by `value`; returns the file's line number of that row.
  int corrupt_copy(const std::string& name, int row, int column, const std::string& value) {
    std::vector<std::string> lines;
    std::ifstream in(path("p.est.csv"));
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    std::size_t header = 0;
    while (header < lines.size() && lines[header].front() == '#') ++header;
    const std::size_t target = header + static_cast<std::size_t>(row);
    std::string& line = lines.at(target);
    std::size_t begin = 0;
    for (int c = 1; c < column; ++c) begin = line.find(',', begin) + 1;
    const std::size_t end = line.find(',', begin);
    line.replace(begin, end - begin, value);
    std::ofstream o(path(name));
    for (const auto& l : lines) o << l << '\n';
    return static_cast<int>(target) + 1;
  }

  std::string out_, err_;
};

TEST_F(PlotTool, WithTruthDrawsTheErrorPanels) {
  // WHEN the estimates are drawn against the truth file and the truth constants
  const int code = plot(path("p.est.csv") + " --truth " + path("p.truth.csv") + " --truth-yaml " +
                        path("p.truth.yaml") + " -o " + path("p.png") + " --json");

  // THEN it succeeds and lists the error panels, the bias panels, the bank's theta and weights
  ASSERT_EQ(code, 0) << err_;
  const std::vector<std::string> expected = {"Heading error vs truth, +-3 sigma",
                                             "Pitch and roll error vs truth, +-3 sigma",
                                             "Gyro biases IMU A, +-3 sigma (truth dashed)",
                                             "Gyro biases IMU B, +-3 sigma (truth dashed)",
                                             "Scale-factor errors (C_A, C_B diagonal) error vs truth, +-3 sigma",
                                             "Misalignments (C_A, C_B off-diagonal) error vs truth, +-3 sigma",
                                             "Table B assembly angle delta error vs truth, +-3 sigma",
                                             "Bank theta estimate, +-1 sigma (truth dashed)",
                                             "Bank weights"};
  EXPECT_EQ(json_strings(out_, "panels"), expected) << out_;

  // AND every estimate row (90 s at 10 Hz after the decimation) was matched with the truth
  EXPECT_EQ(twinspin::testing::json_value(out_, "rows"), 900.0) << out_;
  EXPECT_EQ(twinspin::testing::json_value(out_, "truth_rows"), 900.0) << out_;

  // AND the file is a PNG 10 in wide with 2.6 in per panel, not a blank image
  const std::string png = slurp(path("p.png"));
  const PngSize size = png_size(png);
  EXPECT_EQ(size.width, 10U * kDpi);
  EXPECT_EQ(size.height, static_cast<std::uint32_t>(2.6 * kDpi * static_cast<double>(expected.size()) + 0.5));
  EXPECT_GT(png.size(), 20000U) << "too small for nine panels of curves";
}

TEST_F(PlotTool, WithoutTruthDrawsTheEstimatesAndSigma) {
  // WHEN only the estimates are given
  const int code = plot(path("p.est.csv") + " -o " + path("q.png") + " --json");

  // THEN it draws the estimates with their sigma, nothing against a truth
  ASSERT_EQ(code, 0) << err_;
  const std::vector<std::string> panels = json_strings(out_, "panels");
  ASSERT_EQ(panels.size(), 9U) << out_;
  EXPECT_EQ(panels[0], "Heading estimate, +-3 sigma");
  EXPECT_EQ(panels[1], "Pitch and roll estimate, +-3 sigma");
  for (const auto& p : panels) EXPECT_EQ(p.find("truth"), std::string::npos) << p;
  EXPECT_EQ(twinspin::testing::json_value(out_, "truth_rows"), 0.0) << out_;
  EXPECT_EQ(png_size(slurp(path("q.png"))).width, 10U * kDpi);
}

TEST_F(PlotTool, BadInputExits2NamingFileLineAndColumn) {
  // A number that does not parse: pitch (column 3) of the 5th data row
  const int line = corrupt_copy("bad.csv", 5, 3, "1.2.3");
  EXPECT_EQ(plot(path("bad.csv") + " -o " + path("x.png")), 2);
  EXPECT_NE(err_.find(path("bad.csv") + ":" + std::to_string(line) + ": column 3 (pitch): '1.2.3' is not a number"),
            std::string::npos)
      << err_;

  // Time that does not increase: t of the 7th data row set back to 0
  const int t_line = corrupt_copy("back.csv", 7, 1, "0");
  EXPECT_EQ(plot(path("back.csv") + " -o " + path("x.png")), 2);
  EXPECT_NE(err_.find(path("back.csv") + ":" + std::to_string(t_line) + ": column 1 (t): 0.0 does not increase"),
            std::string::npos)
      << err_;

  // A truth file without the truth columns (the samples file)
  EXPECT_EQ(plot(path("p.est.csv") + " --truth " + path("p.samples.csv") + " -o " + path("x.png")), 2);
  EXPECT_NE(err_.find("header lacks the column(s) heading, pitch, roll"), std::string::npos) << err_;

  // A file that does not exist, and a missing -o
  EXPECT_EQ(plot(path("none.csv") + " -o " + path("x.png")), 2);
  EXPECT_NE(err_.find(path("none.csv") + ": cannot open"), std::string::npos) << err_;
  EXPECT_EQ(plot(path("p.est.csv")), 2);
  EXPECT_FALSE(std::filesystem::exists(path("x.png"))) << "nothing is written on bad input";
  EXPECT_FALSE(lines_of(err_).empty());
}

}  // namespace
}  // namespace twinspin
