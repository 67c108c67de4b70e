// The interchange formats (DATA-FORMATS.md): round trips, strict reading with errors that
// name file, line and column, the point-sampling conversion, and the evaluation of
// estimates against truth (tools/lib/evaluation.h).
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <unistd.h>

#include "fusion/state_layout.h"
#include "fusion/units.h"
#include "sensors/csv/csv_table.h"
#include "sensors/csv/estimates_csv.h"
#include "sensors/csv/samples_csv.h"
#include "sensors/csv/truth_csv.h"
#include "sensors/csv/truth_yaml.h"
#include "tools/lib/evaluation.h"

namespace twinspin {
namespace {

namespace fs = std::filesystem;

/// A fresh directory per test, removed afterwards.
class CsvTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("twinspin_test_csv_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::string write_file(const std::string& name, const std::string& text) const {
    const std::string p = path(name);
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }

  fs::path dir_;
};

std::uint64_t bits(double v) { return std::bit_cast<std::uint64_t>(v); }

void expect_same(double a, double b, const char* what) {
  if (std::isnan(a) || std::isnan(b)) {
    EXPECT_TRUE(std::isnan(a) && std::isnan(b)) << what;
  } else {
    EXPECT_EQ(bits(a), bits(b)) << what << ": " << a << " vs " << b;
  }
}

void expect_same(const Vec3& a, const Vec3& b, const char* what) {
  for (Eigen::Index i = 0; i < 3; ++i) expect_same(a[i], b[i], what);
}

/// Awkward doubles: full 17-digit mantissas, tiny, huge, negative zero, subnormal.
class ValueSource {
 public:
  double next() {
    const auto k = count_++ % 8;
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    switch (k) {
      case 0: return -0.0;
      case 1: return 4.9406564584124654e-324;
      case 2: return u(rng_) * 1e-17;
      case 3: return u(rng_) * 1e300;
      default: return u(rng_) * std::pow(10.0, static_cast<double>(k) - 5.0);
    }
  }
  Vec3 vec() {
    const double a = next(), b = next(), c = next();
    return Vec3(a, b, c);
  }

 private:
  std::mt19937_64 rng_{20240611};
  unsigned count_ = 0;
};

// ---- strict numbers ----------------------------------------------------------------------

TEST(CsvNumbers, ParseDoubleIsStrict) {
  EXPECT_EQ(csv::parse_double("1.5"), 1.5);
  EXPECT_EQ(csv::parse_double(" -2e-3\t"), -2e-3);
  EXPECT_EQ(csv::parse_double("+1"), 1.0);
  EXPECT_FALSE(csv::parse_double("1.2.3"));
  EXPECT_FALSE(csv::parse_double("1e"));
  EXPECT_FALSE(csv::parse_double("0x10"));
  EXPECT_FALSE(csv::parse_double(""));
  EXPECT_FALSE(csv::parse_double("+-1"));
  EXPECT_FALSE(csv::parse_double("inf"));
  EXPECT_FALSE(csv::parse_double("1e999"));
  EXPECT_FALSE(csv::parse_double("nan"));
  ASSERT_TRUE(csv::parse_double("NaN", true));
  EXPECT_TRUE(std::isnan(*csv::parse_double("NaN", true)));
  EXPECT_FALSE(csv::parse_double("inf", true));
}

// ---- round trips -------------------------------------------------------------------------

TEST_F(CsvTest, SamplesRoundTripIsBitExact) {
  ValueSource v;
  std::vector<SyncedSample> in;
  for (int k = 0; k < 50; ++k) {
    SyncedSample s;
    s.t = 1000.0 + 0.01 * k + 1e-13 * k * k;
    s.gyro_a = v.vec();
    s.acc_a = v.vec();
    s.gyro_b = v.vec();
    s.acc_b = v.vec();
    s.enc_a = v.next();
    s.enc_b = v.next();
    s.temp_a = k % 5 == 0 ? std::nan("") : 25.0 + v.next();
    s.temp_b = v.next();
    s.valid_a = k % 7 != 3;
    s.valid_b = k % 11 != 4;
    in.push_back(s);
  }
  const std::string p = path("x.samples.csv");
  csv::write_all_samples(p, in);
  csv::SamplesReader reader(p);
  EXPECT_FALSE(reader.point_sampled());
  std::vector<SyncedSample> out;
  SyncedSample s;
  while (reader.next(s)) out.push_back(s);
  ASSERT_EQ(out.size(), in.size());
  for (std::size_t k = 0; k < in.size(); ++k) {
    SCOPED_TRACE(k);
    expect_same(out[k].t, in[k].t, "t");
    expect_same(out[k].gyro_a, in[k].gyro_a, "gyro_a");
    expect_same(out[k].acc_a, in[k].acc_a, "acc_a");
    expect_same(out[k].gyro_b, in[k].gyro_b, "gyro_b");
    expect_same(out[k].acc_b, in[k].acc_b, "acc_b");
    expect_same(out[k].enc_a, in[k].enc_a, "enc_a");
    expect_same(out[k].enc_b, in[k].enc_b, "enc_b");
    expect_same(out[k].temp_a, in[k].temp_a, "temp_a");
    expect_same(out[k].temp_b, in[k].temp_b, "temp_b");
    EXPECT_EQ(out[k].valid_a, in[k].valid_a);
    EXPECT_EQ(out[k].valid_b, in[k].valid_b);
  }
}

TEST_F(CsvTest, TruthRoundTripIsBitExact) {
  ValueSource v;
  std::vector<TruthRow> in;
  for (int k = 0; k < 30; ++k) {
    TruthRow r;
    r.t = -5.0 + 0.1 * k;
    r.euler = {v.next(), v.next(), v.next()};
    const double w = v.next(), x = v.next(), y = v.next(), z = v.next();
    r.q_b_n = Quat(w, x, y, z);
    r.phi_a = v.next();
    r.phi_b = v.next();
    r.bias_a = v.vec();
    r.bias_b = v.vec();
    if (k % 3 != 0) r.v_n = v.vec();
    in.push_back(r);
  }
  const std::string p = path("x.truth.csv");
  csv::write_all_truth(p, in);
  const auto out = csv::read_all_truth(p);
  ASSERT_EQ(out.size(), in.size());
  for (std::size_t k = 0; k < in.size(); ++k) {
    SCOPED_TRACE(k);
    expect_same(out[k].t, in[k].t, "t");
    expect_same(out[k].euler.heading, in[k].euler.heading, "heading");
    expect_same(out[k].euler.pitch, in[k].euler.pitch, "pitch");
    expect_same(out[k].euler.roll, in[k].euler.roll, "roll");
    for (Eigen::Index i = 0; i < 4; ++i) expect_same(out[k].q_b_n.coeffs()[i], in[k].q_b_n.coeffs()[i], "q");
    expect_same(out[k].phi_a, in[k].phi_a, "phi_a");
    expect_same(out[k].phi_b, in[k].phi_b, "phi_b");
    expect_same(out[k].bias_a, in[k].bias_a, "bias_a");
    expect_same(out[k].bias_b, in[k].bias_b, "bias_b");
    ASSERT_EQ(out[k].v_n.has_value(), in[k].v_n.has_value());
    if (in[k].v_n) expect_same(*out[k].v_n, *in[k].v_n, "v");
  }

  // Without the velocity columns every row reads back without velocity.
  const std::string p2 = path("nov.truth.csv");
  csv::write_all_truth(p2, in, false);
  csv::TruthReader reader(p2);
  EXPECT_FALSE(reader.has_velocity());
  TruthRow r;
  ASSERT_TRUE(reader.next(r));
  EXPECT_FALSE(r.v_n.has_value());
}

TEST_F(CsvTest, TruthYamlRoundTripIsBitExact) {
  ValueSource v;
  TruthConstants in;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      in.C_a(r, c) = v.next();
      in.C_b(r, c) = v.next();
      in.forward_a(r, c) = v.next();
      in.forward_b(r, c) = v.next();
    }
  }
  in.delta = 0.0174532925199432957;
  in.acc_bias_a = v.vec();
  in.acc_bias_b = v.vec();
  in.theta = 6e-4 * kDeg;
  const std::string p = path("x.truth.yaml");
  csv::write_truth_yaml(p, in);
  const TruthConstants out = csv::read_truth_yaml(p);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      expect_same(out.C_a(r, c), in.C_a(r, c), "C_a");
      expect_same(out.C_b(r, c), in.C_b(r, c), "C_b");
      expect_same(out.forward_a(r, c), in.forward_a(r, c), "forward_a");
      expect_same(out.forward_b(r, c), in.forward_b(r, c), "forward_b");
    }
  }
  expect_same(out.delta, in.delta, "delta");
  expect_same(out.acc_bias_a, in.acc_bias_a, "acc_bias_a");
  expect_same(out.acc_bias_b, in.acc_bias_b, "acc_bias_b");
  expect_same(out.theta, in.theta, "theta");

  // The keys are the filter's state names, 1-based row/column.
  std::ifstream f(p);
  const std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\nca_12: "), std::string::npos);
  EXPECT_NE(text.find("\n  fb_33: "), std::string::npos);
  EXPECT_NE(text.find("rad/s^2/sqrt(Hz)"), std::string::npos);
}

TEST_F(CsvTest, TruthYamlErrorsNameKeyAndLine) {
  TruthConstants c;
  const std::string good = path("good.truth.yaml");
  csv::write_truth_yaml(good, c);
  std::ifstream f(good);
  std::vector<std::string> lines;
  for (std::string l; std::getline(f, l);) lines.push_back(l);

  // A value that is not a number: the line of that key.
  std::string bad_text;
  std::size_t bad_line = 0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (lines[i].rfind("cb_21:", 0) == 0) {
      bad_text += "cb_21: 1.2.3\n";
      bad_line = i + 1;
    } else {
      bad_text += lines[i] + "\n";
    }
  }
  ASSERT_GT(bad_line, 0u);
  const std::string bad = write_file("bad.truth.yaml", bad_text);
  try {
    csv::read_truth_yaml(bad);
    FAIL() << "no error";
  } catch (const csv::YamlError& e) {
    EXPECT_EQ(e.key(), "cb_21");
    EXPECT_EQ(e.line(), bad_line);
    EXPECT_EQ(e.file(), bad);
    EXPECT_NE(std::string(e.what()).find("1.2.3"), std::string::npos) << e.what();
  }

  // A missing key.
  std::string missing_text;
  for (const auto& l : lines)
    if (l.rfind("theta:", 0) != 0) missing_text += l + "\n";
  const std::string missing = write_file("missing.truth.yaml", missing_text);
  try {
    csv::read_truth_yaml(missing);
    FAIL() << "no error";
  } catch (const csv::YamlError& e) {
    EXPECT_EQ(e.key(), "theta");
    EXPECT_GE(e.line(), 1u);
  }

  // forward: is optional; without it the forward matrices are the identity.
  std::string no_forward;
  for (const auto& l : lines) {
    if (l.rfind("forward:", 0) == 0) break;
    no_forward += l + "\n";
  }
  const TruthConstants nf = csv::read_truth_yaml(write_file("nf.truth.yaml", no_forward));
  EXPECT_TRUE(nf.forward_a.isIdentity(0.0));
  EXPECT_TRUE(nf.forward_b.isIdentity(0.0));

  // Catchable as the common base too.
  EXPECT_THROW(csv::read_truth_yaml(missing), csv::FormatError);
  EXPECT_THROW(csv::read_truth_yaml(path("does_not_exist.yaml")), csv::FormatError);
}

TEST_F(CsvTest, TruthYamlCarriesTheRealRigErrorsWhenSimulated) {
  // Without them: no keys, and nothing read back.
  const std::string plain = path("plain.truth.yaml");
  csv::write_truth_yaml(plain, TruthConstants{});
  const TruthConstants none = csv::read_truth_yaml(plain);
  EXPECT_FALSE(none.gs_a || none.gs_b || none.tau_b);
  {
    std::ifstream f(plain);
    const std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    EXPECT_EQ(text.find("gs_a"), std::string::npos);
    EXPECT_EQ(text.find("tau_b"), std::string::npos);
  }
  // With them: gs_a_RC, gs_b_RC (row = gyro axis), tau_b, tau_b_drift, bit-exact.
  ValueSource v;
  TruthConstants in;
  Mat3 ga, gb;
  for (int i = 0; i < 9; ++i) {
    ga.data()[i] = 1e-4 * v.next();
    gb.data()[i] = 1e-4 * v.next();
  }
  in.gs_a = ga;
  in.gs_b = gb;
  in.tau_b = 2.125e-3;
  in.tau_b_drift = -3.5e-6;
  const std::string p = path("rig.truth.yaml");
  csv::write_truth_yaml(p, in);
  const TruthConstants out = csv::read_truth_yaml(p);
  ASSERT_TRUE(out.gs_a && out.gs_b && out.tau_b);
  EXPECT_EQ(*out.gs_a, ga);
  EXPECT_EQ(*out.gs_b, gb);
  EXPECT_EQ(*out.tau_b, 2.125e-3);
  EXPECT_EQ(out.tau_b_drift, -3.5e-6);
  std::ifstream f(p);
  std::vector<std::string> lines;
  for (std::string l; std::getline(f, l);) lines.push_back(l);
  const auto has = [&](const std::string& key) {
    return std::any_of(lines.begin(), lines.end(), [&](const std::string& l) { return l.rfind(key + ": ", 0) == 0; });
  };
  EXPECT_TRUE(has("gs_a_12") && has("gs_b_33") && has("tau_b") && has("tau_b_drift"));
  EXPECT_EQ(csv::read_truth_yaml(p).gs_a->coeff(0, 1), ga(0, 1));  // gs_a_12: row 1, column 2
  // A matrix is all nine entries or none: one missing is named.
  std::string partial;
  for (const auto& l : lines)
    if (l.rfind("gs_b_23:", 0) != 0) partial += l + "\n";
  try {
    csv::read_truth_yaml(write_file("partial.truth.yaml", partial));
    FAIL() << "no error";
  } catch (const csv::YamlError& e) {
    EXPECT_EQ(e.key(), "gs_b_23");
  }
}

TEST_F(CsvTest, EstimatesRoundTripIsBitExactWithExtraColumns) {
  ValueSource v;
  std::vector<Estimate> in;
  std::vector<std::vector<double>> extras;
  const Mode modes[] = {Mode::kAlignment, Mode::kAutonomous, Mode::kGnssAided};
  for (int k = 0; k < 20; ++k) {
    Estimate e;
    e.t = 0.5 * k;
    e.euler = {v.next(), v.next(), v.next()};
    e.sigma_euler = {v.next(), v.next(), v.next()};
    const double w = v.next(), x = v.next(), y = v.next(), z = v.next();
    e.q_b_n = Quat(w, x, y, z);
    for (Eigen::Index i = 0; i < state::kN; ++i) {
      e.x[i] = v.next();
      e.sigma[i] = v.next();
    }
    if (k == 7) e.x[state::kDelta] = std::nan("");  // a diverged filter reads back as NaN
    e.theta = v.next();
    e.sigma_theta = v.next();
    e.mode = modes[k % 3];
    in.push_back(e);
    extras.push_back({v.next(), v.next()});
  }
  const std::string p = path("x.estimates.csv");
  {
    csv::EstimatesWriter w(p, {"weight_0", "weight_1"});
    for (std::size_t k = 0; k < in.size(); ++k) w.write(in[k], extras[k]);
    w.close();
  }
  csv::EstimatesReader reader(p, {"weight_1", "weight_0"});
  Estimate e;
  std::size_t k = 0;
  while (reader.next(e)) {
    SCOPED_TRACE(k);
    ASSERT_LT(k, in.size());
    const Estimate& r = in[k];
    expect_same(e.t, r.t, "t");
    expect_same(e.euler.heading, r.euler.heading, "heading");
    expect_same(e.euler.pitch, r.euler.pitch, "pitch");
    expect_same(e.euler.roll, r.euler.roll, "roll");
    expect_same(e.sigma_euler.heading, r.sigma_euler.heading, "sigma_heading");
    expect_same(e.sigma_euler.pitch, r.sigma_euler.pitch, "sigma_pitch");
    expect_same(e.sigma_euler.roll, r.sigma_euler.roll, "sigma_roll");
    for (Eigen::Index i = 0; i < 4; ++i) expect_same(e.q_b_n.coeffs()[i], r.q_b_n.coeffs()[i], "q");
    for (Eigen::Index i = 0; i < state::kN; ++i) {
      expect_same(e.x[i], r.x[i], "x");
      expect_same(e.sigma[i], r.sigma[i], "sigma");
    }
    expect_same(e.theta, r.theta, "theta");
    expect_same(e.sigma_theta, r.sigma_theta, "sigma_theta");
    EXPECT_EQ(e.mode, r.mode);
    ASSERT_EQ(reader.extra().size(), 2u);
    expect_same(reader.extra()[0], extras[k][1], "weight_1");
    expect_same(reader.extra()[1], extras[k][0], "weight_0");
    ++k;
  }
  EXPECT_EQ(k, in.size());

  // The header: states by name, then sigma_<name>, then theta, sigma_theta, mode.
  const auto& cols = csv::estimates_columns();
  EXPECT_EQ(cols.size(), 11u + 2u * state::kN + 3u);
  EXPECT_EQ(cols[11], "phi_a");
  EXPECT_EQ(cols[11 + state::kN], "sigma_phi_a");
  EXPECT_EQ(cols.back(), "mode");
}

TEST_F(CsvTest, EstimatesWriterChecksItsInput) {
  const std::string p = path("w.estimates.csv");
  csv::EstimatesWriter w(p, {"weight_0"});
  Estimate e;
  const double one[] = {1.0};
  EXPECT_THROW(w.write(e), std::invalid_argument);  // extra value missing
  e.t = 1.0;
  w.write(e, one);
  EXPECT_THROW(w.write(e, one), csv::CsvError);  // t does not increase
}

TEST_F(CsvTest, EstimatesUnknownModeIsRejected) {
  const std::string p = path("m.estimates.csv");
  {
    csv::EstimatesWriter w(p);
    Estimate e;
    w.write(e);
  }
  std::ifstream f(p);
  std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  const auto pos = text.rfind("autonomous");
  ASSERT_NE(pos, std::string::npos);
  text.replace(pos, std::string("autonomous").size(), "cruising");
  const std::string bad = write_file("bad.estimates.csv", text);
  try {
    csv::read_all_estimates(bad);
    FAIL() << "no error";
  } catch (const csv::CsvError& e) {
    EXPECT_EQ(e.column(), "mode");
    EXPECT_EQ(e.line(), 3u);  // one comment line, the header, then the row
    EXPECT_NE(std::string(e.what()).find("cruising"), std::string::npos);
  }
}

// ---- reading by name, errors -------------------------------------------------------------

const std::string kHeader =
    "t,gyro_a_x,gyro_a_y,gyro_a_z,acc_a_x,acc_a_y,acc_a_z,gyro_b_x,gyro_b_y,gyro_b_z,"
    "acc_b_x,acc_b_y,acc_b_z,enc_a,enc_b\n";

/// A row of kHeader's 15 columns with t and gyro_a_x given, the rest k-dependent.
std::string row(const std::string& t, const std::string& gyro_a_x = "0.5") {
  return t + "," + gyro_a_x + ",2,3,4,5,6,7,8,9,10,11,12,13,14\n";
}

TEST_F(CsvTest, ColumnsInAnyOrderAndUnknownColumnsIgnored) {
  const std::string p =
      write_file("o.samples.csv",
                 "# a comment\n"
                 "enc_b, acc_b_z,acc_b_y,acc_b_x,gyro_b_z,gyro_b_y,gyro_b_x,foo,acc_a_z,acc_a_y,acc_a_x,"
                 "gyro_a_z,gyro_a_y,gyro_a_x,enc_a,valid_b,t,temp_b\r\n"
                 "15,14,13,12,11,10,9,hello,8,7,6,5,4,3,2,0,0.01,nan\r\n"
                 "# a comment between rows\n"
                 "\n"
                 "-15,14,13,12,11,10,9,x,8,7,6,5,4,3,2,1,0.02,21.5\n");
  const auto s = csv::read_all_samples(p);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].t, 0.01);
  EXPECT_EQ(s[0].gyro_a, Vec3(3, 4, 5));
  EXPECT_EQ(s[0].acc_a, Vec3(6, 7, 8));
  EXPECT_EQ(s[0].gyro_b, Vec3(9, 10, 11));
  EXPECT_EQ(s[0].acc_b, Vec3(12, 13, 14));
  EXPECT_EQ(s[0].enc_a, 2.0);
  EXPECT_EQ(s[0].enc_b, 15.0);
  EXPECT_TRUE(std::isnan(s[0].temp_a));  // column absent
  EXPECT_TRUE(std::isnan(s[0].temp_b));  // "nan" given
  EXPECT_TRUE(s[0].valid_a);             // column absent: default 1
  EXPECT_FALSE(s[0].valid_b);
  EXPECT_EQ(s[1].t, 0.02);
  EXPECT_EQ(s[1].enc_b, -15.0);
  EXPECT_EQ(s[1].temp_b, 21.5);
  EXPECT_TRUE(s[1].valid_b);
}

TEST_F(CsvTest, MissingRequiredColumnNamesItAtTheHeaderLine) {
  std::string header = kHeader;
  header.replace(header.find("gyro_b_y,"), 9, "");
  const std::string p = write_file("m.samples.csv", header + "0,1,2,3,4,5,6,7,8,9,10,11,12,13\n");
  try {
    csv::SamplesReader reader(p);
    FAIL() << "no error";
  } catch (const csv::CsvError& e) {
    EXPECT_EQ(e.line(), 1u);
    EXPECT_EQ(e.column(), "gyro_b_y");
    EXPECT_EQ(e.file(), p);
    EXPECT_NE(std::string(e.what()).find("gyro_b_y"), std::string::npos);
  }
}

TEST_F(CsvTest, BadNumberNamesLineAndColumn) {
  const std::string p = write_file("b.samples.csv", kHeader + row("0.01") + row("0.02", "1.2.3"));
  csv::SamplesReader reader(p);
  SyncedSample s;
  ASSERT_TRUE(reader.next(s));
  try {
    reader.next(s);
    FAIL() << "no error";
  } catch (const csv::CsvError& e) {
    EXPECT_EQ(e.line(), 3u);
    EXPECT_EQ(e.column(), "gyro_a_x");
    EXPECT_EQ(std::string(e.what()), p + ":3: column 'gyro_a_x': not a number: \"1.2.3\"");
  }
}

TEST_F(CsvTest, NanInARequiredColumnIsRejected) {
  const std::string p = write_file("n.samples.csv", kHeader + row("0.01", "nan"));
  try {
    csv::read_all_samples(p);
    FAIL() << "no error";
  } catch (const csv::CsvError& e) {
    EXPECT_EQ(e.line(), 2u);
    EXPECT_EQ(e.column(), "gyro_a_x");
  }
}

TEST_F(CsvTest, TimeMustStrictlyIncrease) {
  const std::string p = write_file("t.samples.csv", "# comment\n" + kHeader + row("0.01") + row("0.02") + row("0.02"));
  try {
    csv::read_all_samples(p);
    FAIL() << "no error";
  } catch (const csv::CsvError& e) {
    EXPECT_EQ(e.line(), 5u);
    EXPECT_EQ(e.column(), "t");
  }
  const std::string p2 = write_file("t2.samples.csv", kHeader + row("0.02") + row("0.01"));
  try {
    csv::read_all_samples(p2);
    FAIL() << "no error";
  } catch (const csv::CsvError& e) {
    EXPECT_EQ(e.line(), 3u);
  }
}

TEST_F(CsvTest, WrongFieldCountIsRejected) {
  const std::string p = write_file("f.samples.csv", kHeader + row("0.01") + "0.02,1,2,3\n");
  try {
    csv::read_all_samples(p);
    FAIL() << "no error";
  } catch (const csv::CsvError& e) {
    EXPECT_EQ(e.line(), 3u);
    EXPECT_NE(std::string(e.what()).find("fields"), std::string::npos) << e.what();
  }
}

TEST_F(CsvTest, ValidFlagMustBeZeroOrOne) {
  std::string header = kHeader;
  header.insert(header.size() - 1, ",valid_a");
  const std::string p = write_file("v.samples.csv", header + "0.01,1,2,3,4,5,6,7,8,9,10,11,12,13,14,0\n" +
                                                        "0.02,1,2,3,4,5,6,7,8,9,10,11,12,13,14,2\n");
  csv::SamplesReader reader(p);
  SyncedSample s;
  ASSERT_TRUE(reader.next(s));
  EXPECT_FALSE(s.valid_a);
  try {
    reader.next(s);
    FAIL() << "no error";
  } catch (const csv::CsvError& e) {
    EXPECT_EQ(e.line(), 3u);
    EXPECT_EQ(e.column(), "valid_a");
  }
}

TEST_F(CsvTest, PointSampledImuIsConvertedToIntervalMeans) {
  std::string header = kHeader;
  header.insert(header.size() - 1, ",valid_b");
  // gyro_a_x point samples 0, 2, 6, 10 -> interval means 0 (first row as is), 1, 4, 8.
  // acc_b_z: 12, 14, 18, 10 -> 12, 13, 16, 14. Encoders stay point samples.
  const std::string p =
      write_file("p.samples.csv", "# recorded by a logger that samples instants\n# imu_sampling: point\n" + header +
                                      "0.00,0,1,1,1,1,1,1,1,1,1,1,12,100,200,1\n"
                                      "0.01,2,1,1,1,1,1,1,1,1,1,1,14,101,201,0\n"
                                      "0.02,6,1,1,1,1,1,1,1,1,1,1,18,102,202,1\n"
                                      "0.03,10,1,1,1,1,1,1,1,1,1,1,10,103,203,1\n");
  csv::SamplesReader reader(p);
  EXPECT_TRUE(reader.point_sampled());
  std::vector<SyncedSample> s;
  for (SyncedSample x; reader.next(x);) s.push_back(x);
  ASSERT_EQ(s.size(), 4u);
  EXPECT_EQ(s[0].gyro_a.x(), 0.0);
  EXPECT_EQ(s[1].gyro_a.x(), 1.0);
  EXPECT_EQ(s[2].gyro_a.x(), 4.0);
  EXPECT_EQ(s[3].gyro_a.x(), 8.0);
  EXPECT_EQ(s[0].acc_b.z(), 12.0);
  EXPECT_EQ(s[1].acc_b.z(), 13.0);
  EXPECT_EQ(s[2].acc_b.z(), 16.0);
  EXPECT_EQ(s[3].acc_b.z(), 14.0);
  EXPECT_EQ(s[2].enc_a, 102.0);
  EXPECT_EQ(s[3].enc_b, 203.0);
  EXPECT_EQ(s[2].gyro_a.y(), 1.0);
  // An interval mean needs both ends: B is invalid where sample k or k-1 is.
  EXPECT_TRUE(s[0].valid_b);
  EXPECT_FALSE(s[1].valid_b);
  EXPECT_FALSE(s[2].valid_b);
  EXPECT_TRUE(s[3].valid_b);
  EXPECT_TRUE(s[3].valid_a);

  // The same data without the comment is taken as interval means already.
  std::ifstream f(p);
  std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  text.replace(text.find("point"), 5, "interval");
  const auto plain = csv::read_all_samples(write_file("i.samples.csv", text));
  EXPECT_EQ(plain[2].gyro_a.x(), 6.0);
}

TEST_F(CsvTest, UnknownImuSamplingValueIsRejected) {
  const std::string p = write_file("u.samples.csv", "# imu_sampling: sometimes\n" + kHeader + row("0"));
  try {
    csv::SamplesReader reader(p);
    FAIL() << "no error";
  } catch (const csv::CsvError& e) {
    EXPECT_EQ(e.line(), 1u);
  }
}

TEST_F(CsvTest, SamplesWriterRejectsNonIncreasingTime) {
  csv::SamplesWriter w(path("w.samples.csv"));
  SyncedSample s;
  s.t = 1.0;
  w.write(s);
  EXPECT_THROW(w.write(s), csv::CsvError);
}

TEST_F(CsvTest, LineLongerThanTheLimitIsRejectedWithItsLine) {
  // GIVEN a row of exactly kMaxLineBytes (padded with spaces) and then a longer one
  const std::string row1 = "1," + std::string(csv::kMaxLineBytes - 3, ' ') + "2";
  ASSERT_EQ(row1.size(), csv::kMaxLineBytes);
  const std::string p =
      write_file("long.csv", "# c\nt,x\n" + row1 + "\n2," + std::string(csv::kMaxLineBytes, '3') + "\n");
  csv::CsvReader reader(p);
  csv::Row row;
  // THEN the first is read, the second refused naming the file and its line
  ASSERT_TRUE(reader.next(row));
  EXPECT_EQ(reader.number(row, 1), 2.0);
  try {
    reader.next(row);
    FAIL() << "no error";
  } catch (const csv::CsvError& e) {
    EXPECT_EQ(e.line(), 4u);
    EXPECT_EQ(std::string(e.what()), p + ":4: line longer than 1048576 bytes");
  }
  // AND a file without any line break fails at its header line
  const std::string q = write_file("one_line.csv", std::string(3 << 20, 'x'));
  try {
    csv::SamplesReader samples(q);
    FAIL() << "no error";
  } catch (const csv::CsvError& e) {
    EXPECT_EQ(std::string(e.what()), q + ":1: line longer than 1048576 bytes");
  }
}

TEST_F(CsvTest, LongLinesEmptyLinesAndALastLineWithoutLineBreakAreRead) {
  // Rows of lengths around the reader's 4 KiB pieces, the last one without '\n'.
  const auto row = [](int t, std::size_t length) {
    std::string r = std::to_string(t) + ",";
    return r + std::string(length - r.size() - 1, ' ') + "7";
  };
  const std::vector<std::size_t> lengths = {4095, 4096, 4094, 8190, 8191, 1, 8190};
  std::string text = "t,x\n\n";
  for (std::size_t i = 0; i + 1 < lengths.size(); ++i)
    text += (lengths[i] == 1 ? std::string("\r") : row(static_cast<int>(i), lengths[i])) + "\n";
  text += row(9, lengths.back());
  const std::string p = write_file("long_rows.csv", text);
  csv::CsvReader reader(p);
  csv::Row r;
  for (std::size_t i = 0; i < lengths.size(); ++i) {
    if (lengths[i] == 1) continue;  // a line with only '\r' is empty
    ASSERT_TRUE(reader.next(r)) << i;
    EXPECT_EQ(r.line(), i + 3);
    EXPECT_EQ(reader.number(r, 0), i + 1 < lengths.size() ? static_cast<double>(i) : 9.0);
    EXPECT_EQ(reader.number(r, 1), 7.0);
  }
  EXPECT_FALSE(reader.next(r));
}

TEST_F(CsvTest, MissingFileIsACsvError) {
  try {
    csv::SamplesReader reader(path("nope.samples.csv"));
    FAIL() << "no error";
  } catch (const csv::CsvError& e) {
    EXPECT_EQ(e.line(), 0u);
  }
}

// ---- evaluation --------------------------------------------------------------------------

TruthRow truth_at(double t) {
  TruthRow r;
  r.t = t;
  r.euler = {10.0 * kDeg, 2.0 * kDeg, -3.0 * kDeg};
  r.bias_a = Vec3(100.0, -50.0, 20.0) * kDph;
  r.bias_b = Vec3(-10.0, 0.0, 30.0) * kDph;
  return r;
}

Estimate estimate_for(const TruthRow& truth) {
  Estimate e;
  e.t = truth.t;
  e.euler = truth.euler;
  e.x[state::kEpsA + 0] = truth.bias_a.x();
  e.x[state::kEpsA + 1] = truth.bias_a.y();
  e.x[state::kEpsA + 2] = truth.bias_a.z();
  e.x[state::kEpsB + 0] = truth.bias_b.x();
  e.x[state::kEpsB + 1] = truth.bias_b.y();
  e.x[state::kEpsB + 2] = truth.bias_b.z();
  return e;
}

TEST(Evaluation, ConstantErrorsGiveThatRmsAndFinalError) {
  std::vector<TruthRow> truth;
  std::vector<Estimate> est;
  for (int k = 0; k < 10; ++k) {
    truth.push_back(truth_at(0.1 * k));
    Estimate e = estimate_for(truth.back());
    e.euler.heading += 1.0 * kDeg;
    e.euler.pitch -= 0.5 * kDeg;
    e.x[state::kEpsA + 2] += 10.0 * kDph;
    e.sigma[state::kEpsA + 2] = 4.0 * kDph;
    e.sigma_euler.heading = 0.25 * kDeg;
    est.push_back(e);
  }
  const auto table = tools::compute_errors(est, truth);
  EXPECT_EQ(table.matched_rows, 10u);
  EXPECT_EQ(table.unmatched_rows, 0u);
  ASSERT_EQ(table.attitude_deg.size(), 3u);
  EXPECT_EQ(table.attitude_deg[0].name, "heading");
  EXPECT_NEAR(table.attitude_deg[0].rms, 1.0, 1e-9);
  EXPECT_NEAR(table.attitude_deg[0].final_err, 1.0, 1e-9);
  EXPECT_NEAR(table.attitude_deg[0].final_sigma, 0.25, 1e-12);
  EXPECT_NEAR(table.attitude_deg[1].rms, 0.5, 1e-9);
  EXPECT_NEAR(table.attitude_deg[1].final_err, -0.5, 1e-9);
  EXPECT_NEAR(table.attitude_deg[2].rms, 0.0, 1e-12);
  ASSERT_EQ(table.bias_dph.size(), 6u);
  EXPECT_EQ(table.bias_dph[2].name, "eps_a_z");
  EXPECT_NEAR(table.bias_dph[2].rms, 10.0, 1e-9);
  EXPECT_NEAR(table.bias_dph[2].final_err, 10.0, 1e-9);
  EXPECT_NEAR(table.bias_dph[2].final_sigma, 4.0, 1e-9);
  EXPECT_NEAR(table.bias_dph[0].rms, 0.0, 1e-12);
  EXPECT_FALSE(table.has_constants);
  EXPECT_TRUE(table.c_ppm.empty());
}

TEST(Evaluation, HeadingErrorWrapsAround) {
  std::vector<TruthRow> truth{truth_at(1.0), truth_at(2.0)};
  std::vector<Estimate> est{estimate_for(truth[0]), estimate_for(truth[1])};
  truth[0].euler.heading = 1.0 * kDeg;
  est[0].euler.heading = 359.0 * kDeg;  // -2 deg
  truth[1].euler.heading = 179.0 * kDeg;
  est[1].euler.heading = -179.0 * kDeg;  // +2 deg
  const auto table = tools::compute_errors(est, truth);
  EXPECT_NEAR(table.attitude_deg[0].rms, 2.0, 1e-9);
  EXPECT_NEAR(table.attitude_deg[0].final_err, 2.0, 1e-9);
}

TEST(Evaluation, RmsOverTheWindowFromAndDecimatedEstimates) {
  std::vector<TruthRow> truth;
  truth.reserve(10);
  for (int k = 0; k < 10; ++k) truth.push_back(truth_at(k));
  // Estimates at t = 0, 2, 4, 6, 8 and one at 8.5 that has no truth row.
  std::vector<Estimate> est;
  for (int k = 0; k < 10; k += 2) {
    Estimate e = estimate_for(truth[static_cast<std::size_t>(k)]);
    e.euler.roll += (k < 4 ? 10.0 : (k == 8 ? 4.0 : 3.0)) * kDeg;  // errors 10, 10, 3, 3, 4
    est.push_back(e);
  }
  Estimate odd = estimate_for(truth_at(8.5));
  est.push_back(odd);
  tools::EvalOptions opt;
  opt.from_s = 4.0;
  const auto table = tools::compute_errors(est, truth, std::nullopt, opt);
  EXPECT_EQ(table.estimate_rows, 6u);
  EXPECT_EQ(table.matched_rows, 5u);
  EXPECT_EQ(table.unmatched_rows, 1u);
  EXPECT_EQ(table.window_rows, 3u);
  EXPECT_EQ(table.t_final, 8.0);
  EXPECT_NEAR(table.attitude_deg[2].rms, std::sqrt((9.0 + 9.0 + 16.0) / 3.0), 1e-9);
  EXPECT_NEAR(table.attitude_deg[2].final_err, 4.0, 1e-9);

  // A time stamp that differs by more than the tolerance does not match.
  std::vector<Estimate> shifted{estimate_for(truth_at(3.0 + 1e-6))};
  EXPECT_EQ(tools::compute_errors(shifted, truth).matched_rows, 0u);
  std::vector<Estimate> close_enough{estimate_for(truth_at(3.0 + 1e-10))};
  EXPECT_EQ(tools::compute_errors(close_enough, truth).matched_rows, 1u);
}

TEST(Evaluation, ScaleAndMisalignmentInPpmAndDeltaInArcmin) {
  TruthConstants k;
  k.C_a(0, 1) = 100e-6;  // ca_12
  k.C_b(2, 0) = -40e-6;  // cb_31
  k.delta = 1.0 * kDeg;
  std::vector<TruthRow> truth{truth_at(0.0)};
  Estimate e = estimate_for(truth[0]);
  e.x[state::c_index(state::kCA, 0, 1)] = 150e-6;
  e.sigma[state::c_index(state::kCA, 0, 1)] = 30e-6;
  e.x[state::c_index(state::kCB, 2, 0)] = -40e-6;
  e.x[state::kDelta] = 1.0 * kDeg + 2.0 / 60.0 * kDeg;  // +2 arcmin
  e.sigma[state::kDelta] = 0.5 / 60.0 * kDeg;
  std::vector<Estimate> est{e};
  const auto table = tools::compute_errors(est, truth, k);
  ASSERT_TRUE(table.has_constants);
  ASSERT_EQ(table.c_ppm.size(), 18u);
  const auto find = [&](const std::string& name) {
    for (const auto& s : table.c_ppm)
      if (s.name == name) return s;
    ADD_FAILURE() << name;
    return tools::ErrorStat{};
  };
  EXPECT_NEAR(find("ca_12").final_err, 50.0, 1e-6);
  EXPECT_NEAR(find("ca_12").final_sigma, 30.0, 1e-6);
  EXPECT_NEAR(find("cb_31").final_err, 0.0, 1e-9);
  EXPECT_NEAR(find("ca_21").final_err, 0.0, 1e-9);
  ASSERT_TRUE(table.delta_arcmin);
  EXPECT_NEAR(table.delta_arcmin->final_err, 2.0, 1e-9);
  EXPECT_NEAR(table.delta_arcmin->final_sigma, 0.5, 1e-9);

  const std::string json = tools::format_error_json(table);
  EXPECT_NE(json.find("\"heading_final_err_deg\": 0"), std::string::npos) << json;
  EXPECT_NE(json.find("\"ca_12_final_err_ppm\": "), std::string::npos);
  EXPECT_NE(json.find("\"delta_final_sigma_arcmin\": "), std::string::npos);
  EXPECT_NE(json.find("\"eps_b_z_rms_dph\": "), std::string::npos);
}

TEST(Evaluation, UnsortedInputIsRejected) {
  std::vector<TruthRow> truth{truth_at(1.0), truth_at(0.5)};
  std::vector<Estimate> est{estimate_for(truth[0])};
  EXPECT_THROW(tools::compute_errors(est, truth), std::invalid_argument);
}

}  // namespace
}  // namespace twinspin
