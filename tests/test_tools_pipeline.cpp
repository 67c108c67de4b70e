// Golden replay: the whole tool pipeline twinspin-sim -> twinspin-replay -> twinspin-eval,
// run as a user would, plus replay's --decimate, its exit code 2 and messages on bad input,
// and the simulator's determinism. Needs the three tools built (dependencies of this test
// target); fails when one is missing. About 2 s in Release.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sensors/csv/estimates_csv.h"
#include "tests/support/tool_runner.h"

namespace twinspin {
namespace {

using twinspin::testing::json_value;
using twinspin::testing::slurp;

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::vector<std::string> split_fields(const std::string& line) {
  std::vector<std::string> fields;
  std::size_t begin = 0;
  for (;;) {
    const std::size_t comma = line.find(',', begin);
    fields.push_back(line.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin));
    if (comma == std::string::npos) return fields;
    begin = comma + 1;
  }
}

std::string join_fields(const std::vector<std::string>& fields) {
  std::string s;
  for (std::size_t i = 0; i < fields.size(); ++i) s += (i != 0 ? "," : "") + fields[i];
  return s;
}

bool is_comment(const std::string& line) { return !line.empty() && line.front() == '#'; }

/// Index (0-based) into lines of the header: the first line that is not a '#' comment.
std::size_t header_index(const std::vector<std::string>& lines) {
  std::size_t i = 0;
  while (i < lines.size() && is_comment(lines[i])) ++i;
  return i;
}

/// The CSV file as a header (column names) and data lines.
struct CsvText {
  std::vector<std::string> columns;
  std::size_t data_lines = 0;
};

CsvText parse_csv_text(const std::string& text) {
  const std::vector<std::string> lines = split_lines(text);
  CsvText c;
  const std::size_t h = header_index(lines);
  if (h >= lines.size()) return c;
  c.columns = split_fields(lines[h]);
  for (std::size_t i = h + 1; i < lines.size(); ++i)
    if (!lines[i].empty() && !is_comment(lines[i])) ++c.data_lines;
  return c;
}

std::size_t column_index(const std::vector<std::string>& columns, const std::string& name) {
  return static_cast<std::size_t>(std::find(columns.begin(), columns.end(), name) - columns.begin());
}

class ToolsPipeline : public twinspin::testing::ToolTest {
 protected:
  void SetUp() override {
    ToolTest::SetUp();
    if (HasFatalFailure()) return;
    for (const char* tool : {"twinspin-sim", "twinspin-replay", "twinspin-eval"}) {
      require_tool(tool);
      if (HasFatalFailure()) return;
    }
  }

  /// twinspin-sim of the golden scenario (MODEL.md §10 "paper", 180 s at 100 Hz, 60 s still)
  /// into PREFIX.*; a test failure when it does not exit 0.
  void simulate(const std::string& prefix, unsigned seed = 7, double duration_s = 180.0) {
    std::string out, err;
    const int code = run("twinspin-sim",
                         "--scenario paper --duration " + std::to_string(duration_s) + " --rate 100 --seed " +
                             std::to_string(seed) + " --still-duration 60 -o " + path(prefix),
                         out, err);
    ASSERT_EQ(code, 0) << err;
  }
};

TEST_F(ToolsPipeline, GoldenReplayMeetsTheAccuracy) {
  // GIVEN the paper scenario simulated for 180 s at 100 Hz with seed 7 (60 s still first)
  simulate("p");
  ASSERT_FALSE(HasFatalFailure());

  // WHEN it is replayed through the estimator and the estimates evaluated against the truth
  std::string replay_out, replay_err, eval_out, eval_err;
  const int replay_code =
      run("twinspin-replay", path("p.samples.csv") + " -o " + path("p.est.csv") + " --json", replay_out, replay_err);
  const int eval_code =
      run("twinspin-eval",
          path("p.est.csv") + " " + path("p.truth.csv") + " --truth-yaml " + path("p.truth.yaml") + " --json", eval_out,
          eval_err);

  // THEN both tools succeed
  ASSERT_EQ(replay_code, 0) << replay_err;
  ASSERT_EQ(eval_code, 0) << eval_err;

  // AND the replay read every input row and wrote one estimate per row after the levelling
  // (the default 10 s of levelling = 1000 rows at 100 Hz write nothing)
  const double rows = json_value(replay_out, "rows");
  const double written = json_value(replay_out, "written");
  EXPECT_EQ(rows, 18000.0) << replay_out;
  EXPECT_EQ(written, rows) << "a row for every input row, levelling included: " << replay_out;

  // AND the estimates file has the documented header and as many data lines as reported
  const CsvText est = parse_csv_text(slurp(path("p.est.csv")));
  ASSERT_FALSE(est.columns.empty()) << "no header in " << path("p.est.csv");
  EXPECT_EQ(est.columns.front(), "t");
  EXPECT_EQ(est.columns.back(), "mode");
  for (const char* name : {"t", "heading", "pitch", "roll", "eps_a_z", "sigma_eps_a_z", "theta", "mode"})
    EXPECT_LT(column_index(est.columns, name), est.columns.size()) << "column " << name << " missing";
  EXPECT_EQ(static_cast<double>(est.data_lines), written);

  // AND the attitude ends within 0.5 deg of the truth
  for (const char* angle : {"heading", "pitch", "roll"}) {
    const double e = json_value(eval_out, std::string(angle) + "_final_err_deg");
    ASSERT_FALSE(std::isnan(e)) << angle << " missing in\n" << eval_out;
    EXPECT_LT(std::abs(e), 0.5) << angle << "\n" << eval_out;
  }

  // AND the estimate of IMU A's z gyro bias ends within 3 of its own sigmas of the truth
  const double eps_err = json_value(eval_out, "eps_a_z_final_err_dph");
  const double eps_sigma = json_value(eval_out, "eps_a_z_final_sigma_dph");
  ASSERT_FALSE(std::isnan(eps_err)) << eval_out;
  ASSERT_FALSE(std::isnan(eps_sigma)) << eval_out;
  EXPECT_GT(eps_sigma, 0.0) << eval_out;
  EXPECT_LE(std::abs(eps_err), 3.0 * eps_sigma) << eval_out;
}

TEST_F(ToolsPipeline, DecimateWritesOneRowInTen) {
  // GIVEN the golden samples file
  simulate("p");
  ASSERT_FALSE(HasFatalFailure());

  // WHEN it is replayed in full and with --decimate 10
  std::string out_full, err_full, out_dec, err_dec;
  ASSERT_EQ(run("twinspin-replay", path("p.samples.csv") + " -o " + path("full.csv") + " --json", out_full, err_full),
            0)
      << err_full;
  ASSERT_EQ(run("twinspin-replay", path("p.samples.csv") + " -o " + path("dec.csv") + " --decimate 10 --json", out_dec,
                err_dec),
            0)
      << err_dec;

  // THEN the decimated file has one data line for every ten of the full one, as reported
  const std::size_t full_lines = parse_csv_text(slurp(path("full.csv"))).data_lines;
  const std::size_t dec_lines = parse_csv_text(slurp(path("dec.csv"))).data_lines;
  ASSERT_GT(full_lines, 0u);
  EXPECT_EQ(dec_lines, (full_lines + 9) / 10) << "full " << full_lines << ", decimated " << dec_lines;
  EXPECT_EQ(static_cast<double>(dec_lines), json_value(out_dec, "written")) << out_dec;
  EXPECT_EQ(json_value(out_dec, "rows"), json_value(out_full, "rows")) << "all rows are still read";
}

TEST_F(ToolsPipeline, ReplayWithGnssIsAidedAndCountsTheFixes) {
  // GIVEN the golden scenario with 5 Hz GNSS velocity, 5 % outliers (twinspin-sim writes
  // p.gnss.csv)
  std::string out, err;
  ASSERT_EQ(run("twinspin-sim",
                "--scenario paper --duration 120 --rate 100 --seed 7 --still-duration 60 --gnss-rate 5 "
                "--gnss-sigma-v 0.1 --gnss-outlier-prob 0.05 -o " +
                    path("g"),
                out, err),
            0)
      << err;
  // WHEN it is replayed with --gnss
  ASSERT_EQ(
      run("twinspin-replay",
          path("g.samples.csv") + " -o " + path("g.est.csv") + " --gnss " + path("g.gnss.csv") + " --json", out, err),
      0)
      << err;
  // THEN the summary counts the fixes: nearly all used, the outliers rejected by the gate
  const double fixes = json_value(out, "gnss_fixes");
  EXPECT_GT(fixes, 5.0 * 110.0) << out;
  EXPECT_GT(json_value(out, "gnss_used"), 0.85 * fixes) << out;
  EXPECT_GE(json_value(out, "gnss_rejected_gate"), 5.0) << out;
  EXPECT_EQ(json_value(out, "gnss_rejected_accuracy"), 0.0) << out;
  // and the estimates say gnss_aided after levelling
  EXPECT_NE(slurp(path("g.est.csv")).find("gnss_aided"), std::string::npos);
}

TEST_F(ToolsPipeline, BankWritesThetaAndNormalisedWeights) {
  // GIVEN the golden samples file
  simulate("p");
  ASSERT_FALSE(HasFatalFailure());
  // WHEN it is replayed through a grid bank of 4
  std::string out, err;
  ASSERT_EQ(run("twinspin-replay", path("p.samples.csv") + " -o " + path("bank.csv") + " --bank 4 --json", out, err), 0)
      << err;
  // THEN the summary names the bank and theta lies inside the grid
  EXPECT_EQ(json_value(out, "bank_size"), 4.0) << out;
  const double theta = json_value(out, "theta_dps2_rthz");
  EXPECT_GT(theta, 0.0) << out;
  EXPECT_LT(theta, 3e-3) << out;
  // and every row carries theta, sigma_theta and four weights that sum to 1
  twinspin::csv::EstimatesReader reader(path("bank.csv"), {"weight_0", "weight_1", "weight_2", "weight_3"});
  twinspin::Estimate e;
  std::size_t rows = 0;
  while (reader.next(e)) {
    double sum = 0.0;
    for (double w : reader.extra()) {
      ASSERT_GE(w, 0.0);
      sum += w;
    }
    ASSERT_NEAR(sum, 1.0, 1e-9) << "row " << rows;
    ASSERT_GE(e.sigma_theta, 0.0);
    ++rows;
  }
  EXPECT_EQ(static_cast<double>(rows), json_value(out, "written"));
  // and a bank beyond 32 filters is refused as a bad argument
  EXPECT_EQ(run("twinspin-replay", path("p.samples.csv") + " -o " + path("x.csv") + " --bank 33", out, err), 2);
}

TEST_F(ToolsPipeline, BadNumberIsReportedWithFileLineAndColumn) {
  // GIVEN a samples file whose data line 3 has a non-number in gyro_a_x
  simulate("s", 7, 2.0);
  ASSERT_FALSE(HasFatalFailure());
  std::vector<std::string> lines = split_lines(slurp(path("s.samples.csv")));
  const std::size_t h = header_index(lines);
  ASSERT_LT(h + 3, lines.size());
  const std::size_t col = column_index(split_fields(lines[h]), "gyro_a_x");
  ASSERT_LT(col, split_fields(lines[h]).size()) << lines[h];
  std::size_t bad = h;  // becomes the index of data line 3 (skipping any comment lines among the data)
  for (int data = 0; data < 3;) {
    ++bad;
    ASSERT_LT(bad, lines.size());
    if (!lines[bad].empty() && !is_comment(lines[bad])) ++data;
  }
  std::vector<std::string> fields = split_fields(lines[bad]);
  fields[col] = "zz";
  lines[bad] = join_fields(fields);
  std::ofstream f(path("bad.samples.csv"));
  for (const auto& l : lines) f << l << '\n';
  f.close();
  const std::string line_no = std::to_string(bad + 1);  // lines are reported 1-based

  // WHEN it is replayed
  std::string out, err;
  const int code = run("twinspin-replay", path("bad.samples.csv") + " -o " + path("bad.est.csv"), out, err);

  // THEN the exit code is 2 (bad input) and stderr names the file, the line and the column
  EXPECT_EQ(code, 2) << err;
  EXPECT_NE(err.find("bad.samples.csv:" + line_no + ":"), std::string::npos) << "line " << line_no << ": " << err;
  EXPECT_NE(err.find("gyro_a_x"), std::string::npos) << err;
  EXPECT_NE(err.find("bad.samples.csv:" + line_no + ": column 'gyro_a_x': not a number: \"zz\""), std::string::npos)
      << err;
}

TEST_F(ToolsPipeline, MissingColumnIsReported) {
  // GIVEN a samples file without the enc_b column
  simulate("s", 7, 2.0);
  ASSERT_FALSE(HasFatalFailure());
  std::vector<std::string> lines = split_lines(slurp(path("s.samples.csv")));
  const std::size_t h = header_index(lines);
  ASSERT_LT(h, lines.size());
  const std::size_t col = column_index(split_fields(lines[h]), "enc_b");
  ASSERT_LT(col, split_fields(lines[h]).size()) << lines[h];
  std::ofstream f(path("noenc.samples.csv"));
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (i < h || is_comment(lines[i]) || lines[i].empty()) {
      f << lines[i] << '\n';
      continue;
    }
    std::vector<std::string> fields = split_fields(lines[i]);
    ASSERT_LT(col, fields.size()) << "line " << i + 1;
    fields.erase(fields.begin() + static_cast<std::ptrdiff_t>(col));
    f << join_fields(fields) << '\n';
  }
  f.close();

  // WHEN it is replayed
  std::string out, err;
  const int code = run("twinspin-replay", path("noenc.samples.csv") + " -o " + path("noenc.est.csv"), out, err);

  // THEN the exit code is 2 and stderr names the file and the missing column
  EXPECT_EQ(code, 2) << err;
  EXPECT_NE(err.find("noenc.samples.csv"), std::string::npos) << err;
  EXPECT_NE(err.find("enc_b"), std::string::npos) << err;
}

TEST_F(ToolsPipeline, MissingFileIsBadInput) {
  // GIVEN no file at the samples path
  // WHEN it is replayed
  std::string out, err;
  const int code = run("twinspin-replay", path("missing.samples.csv") + " -o " + path("m.est.csv"), out, err);

  // THEN the exit code is 2 and stderr names the file
  EXPECT_EQ(code, 2) << err;
  EXPECT_NE(err.find("missing.samples.csv"), std::string::npos) << err;
}

TEST_F(ToolsPipeline, UnknownConfigKeyIsReportedWithItsLine) {
  // GIVEN a valid samples file and an estimator YAML with an unknown key on line 2
  simulate("s", 7, 2.0);
  ASSERT_FALSE(HasFatalFailure());
  std::ofstream(path("bogus.yaml")) << "filter:\n  bogus_key: 1\n";

  // WHEN it is replayed with that configuration
  std::string out, err;
  const int code =
      run("twinspin-replay", path("s.samples.csv") + " -o " + path("s.est.csv") + " --config " + path("bogus.yaml"),
          out, err);

  // THEN the exit code is 2 and stderr names the file, line 2 and the key
  EXPECT_EQ(code, 2) << err;
  EXPECT_NE(err.find("bogus.yaml:2:"), std::string::npos) << err;
  EXPECT_NE(err.find("bogus_key"), std::string::npos) << err;
}

TEST_F(ToolsPipeline, NonScalarConfigKeyIsBadInputWithItsLine) {
  // GIVEN a valid samples file and an estimator YAML whose key on line 3 is a list
  simulate("s", 7, 2.0);
  ASSERT_FALSE(HasFatalFailure());
  std::ofstream(path("list_key.yaml")) << "filter:\n  theta_dps2_rthz: 0.001\n  [a, b]: 1\n";

  // WHEN it is replayed with that configuration
  std::string out, err;
  const int code =
      run("twinspin-replay", path("s.samples.csv") + " -o " + path("s.est.csv") + " --config " + path("list_key.yaml"),
          out, err);

  // THEN the exit code is 2 (not an abort) and stderr names the file, line 3 and the section
  EXPECT_EQ(code, 2) << err;
  EXPECT_NE(err.find("list_key.yaml:3: key 'filter': a key must be a word"), std::string::npos) << err;
}

TEST_F(ToolsPipeline, SameSeedSameSamples) {
  // GIVEN two simulations with the same seed and one with another seed
  simulate("a", 7, 30.0);
  simulate("b", 7, 30.0);
  simulate("c", 8, 30.0);
  ASSERT_FALSE(HasFatalFailure());

  // WHEN their samples files are read
  const std::string a = slurp(path("a.samples.csv"));
  const std::string b = slurp(path("b.samples.csv"));
  const std::string c = slurp(path("c.samples.csv"));

  // THEN the same seed gives byte-identical files (and the seed does matter)
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(parse_csv_text(a).data_lines, 3000u);
  EXPECT_TRUE(a == b) << "samples files differ for the same seed (sizes " << a.size() << ", " << b.size() << ")";
  EXPECT_NE(a, c) << "another seed gives the same samples";
}

}  // namespace
}  // namespace twinspin
