// The persisted learned state (daemon/state_file.h): round trip, and refusals —
// truncated, bit-flipped, foreign, too old, missing — with a message and no crash.
#include <filesystem>
#include <fstream>
#include <random>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "daemon/state_file.h"

namespace twinspin::daemon {
namespace {

LearnedState sample_state() {
  std::mt19937_64 rng(9);
  std::normal_distribution<double> n(0.0, 1.0);
  LearnedState s;
  s.rig_id = "rig-0042";
  s.saved_unix_s = 1.8e9;
  for (int i = 0; i < state::kN; ++i) s.prior.x(i) = 1e-3 * n(rng);
  StateMat L = StateMat::Zero();
  for (int i = 0; i < state::kN; ++i)
    for (int j = 0; j <= i; ++j) L(i, j) = 1e-3 * n(rng);
  s.prior.P = L * L.transpose();
  s.prior.theta = 1.0471975511965976e-05;
  s.prior.sigma_theta = 3e-7;
  s.encoder_a = {{1, 3.5e-3, -1e-3}, {2, 1e-4, 2e-4}};
  s.prior.accel_bias_b = Vec3(0.01, -0.02, 0.03);
  s.gyro_temp_coeff_a = Vec3(1e-5, 0.0, -2e-5);
  return s;
}

std::string temp_path(const char* name) {
  return (std::filesystem::temp_directory_path() / (std::string("twinspin_state_") + name)).string();
}

TEST(StateFile, RoundTripIsExact) {
  const LearnedState s = sample_state();
  const std::string path = temp_path("rt.yaml");
  save_state(path, s);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));  // renamed into place
  const LoadResult r = load_state(path, "rig-0042", 1.8e9 + 10.0, 86400.0);
  ASSERT_TRUE(r.state) << r.reason;
  EXPECT_EQ(r.state->prior.x, s.prior.x);
  EXPECT_EQ(r.state->prior.P, s.prior.P);
  EXPECT_EQ(r.state->prior.theta, s.prior.theta);
  ASSERT_EQ(r.state->encoder_a.size(), 2u);
  EXPECT_EQ(r.state->encoder_a[1].b, 2e-4);
  EXPECT_EQ(r.state->prior.accel_bias_b, s.prior.accel_bias_b);
  EXPECT_EQ(r.state->gyro_temp_coeff_a, s.gyro_temp_coeff_a);
}

TEST(StateFile, CorruptForeignOldAndMissingFilesAreRefusedWithTheReason) {
  const std::string text = serialise(sample_state());
  auto reason = [&](const std::string& t, const std::string& rig = "rig-0042", double now = 1.8e9 + 1.0) {
    const LoadResult r = parse_state(t, "state.yaml", rig, now, 86400.0);
    EXPECT_FALSE(r.state);
    return r.reason;
  };
  // truncated anywhere: no checksum line or a short one
  for (std::size_t cut : {std::size_t{0}, text.size() / 2, text.size() - 5})
    EXPECT_NE(reason(text.substr(0, cut)).find("checksum"), std::string::npos) << cut;
  // every single bit flip in the body is caught (sampled across the file)
  for (std::size_t i = 0; i < text.rfind("checksum"); i += 97) {
    for (int bit : {0, 3, 6}) {
      std::string t = text;
      t[i] = static_cast<char>(t[i] ^ (1 << bit));
      EXPECT_NE(reason(t).find("checksum mismatch"), std::string::npos) << "byte " << i << " bit " << bit;
    }
  }
  EXPECT_NE(reason(text, "rig-0007").find("rig 'rig-0007'"), std::string::npos);
  EXPECT_NE(reason(text, "rig-0042", 1.8e9 + 2 * 86400.0).find("old"), std::string::npos);
  EXPECT_NE(reason("garbage\n").find("checksum"), std::string::npos);
  const LoadResult missing = load_state(temp_path("missing.yaml"), "rig-0042", 0.0, 1.0);
  EXPECT_FALSE(missing.state);
  EXPECT_EQ(missing.reason, "no state file");
}

TEST(StateFile, AFileOfThe27StateFilterIsReadWithTheRealRigStatesZero) {
  // GIVEN the file an earlier version wrote: x and P of MODEL.md §5's 27 states only
  LearnedState s = sample_state();
  std::string text = serialise(s);
  const auto replace_line = [&](const std::string& key, const std::string& line) {
    const std::size_t at = text.find("\n" + key + ": ") + 1;
    text.replace(at, text.find('\n', at) - at, line);
  };
  std::string x = "x: [", P = "P: [";
  for (int i = 0; i < state::kNThesis; ++i) {
    x += fmt::format("{}{:.17g}", i ? ", " : "", s.prior.x(i));
    for (int j = 0; j < state::kNThesis; ++j) P += fmt::format("{}{:.17g}", i + j ? ", " : "", s.prior.P(i, j));
  }
  replace_line("x", x + "]");
  replace_line("P", P + "]");
  const std::size_t sum = text.rfind("checksum: ");
  text = text.substr(0, sum) + fmt::format("checksum: {:016x}\n", fnv1a64(text.substr(0, sum)));
  // WHEN it is read
  const LoadResult r = parse_state(text, "state.yaml", "rig-0042", 1.8e9 + 1.0, 86400.0);
  // THEN its states are the first 27 and G, tau are zero with a zero covariance block (the
  // filter keeps its own prior there: GridBank::start_from)
  ASSERT_TRUE(r.state) << r.reason;
  EXPECT_EQ(r.state->prior.x.head<state::kNThesis>(), s.prior.x.head<state::kNThesis>());
  EXPECT_EQ((r.state->prior.P.topLeftCorner<state::kNThesis, state::kNThesis>()),
            (s.prior.P.topLeftCorner<state::kNThesis, state::kNThesis>()));
  EXPECT_EQ(r.state->prior.x.tail<state::kNRig>().cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(r.state->prior.P.bottomRows<state::kNRig>().cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(r.state->prior.P.rightCols<state::kNRig>().cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(r.state->prior.theta, s.prior.theta);
  // AND any other length is refused with both lengths named
  replace_line("x", "x: [1, 2, 3]");
  const std::size_t sum2 = text.rfind("checksum: ");
  text = text.substr(0, sum2) + fmt::format("checksum: {:016x}\n", fnv1a64(text.substr(0, sum2)));
  const LoadResult bad = parse_state(text, "state.yaml", "rig-0042", 1.8e9 + 1.0, 86400.0);
  EXPECT_FALSE(bad.state);
  EXPECT_NE(bad.reason.find("x: expected 46 numbers (or 27"), std::string::npos) << bad.reason;
}

TEST(StateFile, SaveIntoAMissingDirectoryFailsWithThePath) {
  try {
    save_state("/nonexistent-dir/state.yaml", sample_state());
    FAIL() << "saved into a directory that does not exist";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/state.yaml.tmp"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace twinspin::daemon
