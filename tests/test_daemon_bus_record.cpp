// twinspinctl record (tools/ctl/record.h): a run of twinspind recorded off the bus replays
// offline with twinspin-replay.
//   * the simulator at 500 Hz in real time, its receiver at 5 Hz: every sample is recorded
//     (sequence numbers without a gap, t steps of 2 ms), the fixes too; twinspin-replay
//     reads both files and runs over every row;
//   * a daemon that publishes no samples: record says so and fails (never an empty file
//     and exit 0); no daemon: exit 2;
//   * the Recorder alone: a sequence jump is counted as lost samples, a sample going back
//     (a restarted daemon) is not written.
#include <string>

#include <gtest/gtest.h>

#include "daemon/bus/messages.h"
#include "sensors/csv/gnss_csv.h"
#include "sensors/csv/samples_csv.h"
#include "tests/support/daemon_runner.h"
#include "tools/ctl/recorder.h"

using namespace twinspin;
using twinspin::testing::eventually;
using twinspin::testing::json_value;
using twinspin::testing::slurp;
using twinspin::testing::tool_path;

class DaemonBusRecord : public twinspin::testing::DaemonTest {};

TEST_F(DaemonBusRecord, ARunAt500HzIsRecordedWithoutALostSampleAndReplaysOffline) {
  // GIVEN the simulator at 500 Hz in real time, still, its receiver at 5 Hz, 20 s of data;
  // the sensors start once the recorder's three readers (samples, fixes, Health) matched
  auto edits = recorded_run_edits("off");
  edits.emplace_back("sim.duration_s", "20");
  const std::string config = write_config(edits);
  start_daemon(config);
  ASSERT_TRUE(daemon_logged("reader(s) of the data topics", 30.0)) << daemon_log();
  // WHEN 12 s of sample time are recorded
  const std::string prefix = path("run");
  twinspin::testing::Child rec({tool_path("twinspinctl").string(), "--config", config, "--timeout", "60", "record",
                                "-o", prefix, "--duration", "12"},
                               path("record.out"), path("record.err"));
  // THEN it ends by itself with exit 0 and says nothing was lost (quiet when piped: no progress)
  ASSERT_EQ(rec.wait(120.0), 0) << slurp(path("record.out")) << slurp(path("record.err")) << daemon_log();
  const std::string said = slurp(path("record.out"));
  EXPECT_NE(said.find("no sample lost"), std::string::npos) << said;
  EXPECT_EQ(slurp(path("record.err")), "");
  // ... every sample from the daemon's first is there, 2 ms apart (the sequence numbers said so)
  const std::vector<SyncedSample> samples = csv::read_all_samples(prefix + ".samples.csv");
  ASSERT_GE(samples.size(), 6001u);
  EXPECT_NE(said.find(fmt::format("{} samples", samples.size())), std::string::npos) << said;
  EXPECT_NE(said.find("seq 0)"), std::string::npos) << said;
  std::size_t steps_off = 0;
  for (std::size_t i = 1; i < samples.size(); ++i)
    steps_off += std::abs(samples[i].t - samples[i - 1].t - 0.002) > 1e-9;
  EXPECT_EQ(steps_off, 0u);
  EXPECT_NEAR(samples.back().t - samples.front().t, 12.0, 0.01);
  // ... and the receiver's fixes (5 Hz over 12 s)
  csv::GnssReader gnss(prefix + ".gnss.csv");
  GnssFix f;
  std::size_t fixes = 0;
  while (gnss.next(f)) ++fixes;
  EXPECT_NEAR(static_cast<double>(fixes), 60.0, 2.0);
  EXPECT_EQ(daemon_.stop(30.0), 0) << daemon_log();

  // WHEN the recording is replayed offline: it runs over every row and takes every fix
  std::string out, err;
  ASSERT_EQ(run("twinspin-replay",
                fmt::format("'{0}.samples.csv' -o '{1}' --gnss '{0}.gnss.csv' --level-s 5 --json", prefix,
                            path("replayed.estimates.csv")),
                out, err),
            0)
      << out << err;
  EXPECT_EQ(json_value(out, "rows"), static_cast<double>(samples.size())) << out;
  EXPECT_EQ(json_value(out, "gnss_fixes"), static_cast<double>(fixes)) << out;
  EXPECT_EQ(json_value(out, "invalid_samples"), 0.0) << out;
}

TEST_F(DaemonBusRecord, ADaemonWithoutSamplesIsNamedAndNoDaemonIsExit2) {
  // GIVEN a daemon whose config turns the samples off
  const std::string config = write_config({{"publish.samples", "false"}, {"dds.shared_memory", "off"}});
  start_daemon(config);
  ASSERT_TRUE(daemon_ready(30.0)) << daemon_log();
  // THEN record fails with the reason (exit 1), not an empty recording
  std::string out, err;
  EXPECT_EQ(ctl(config, "--timeout 5 record -o '" + path("none") + "'", out, err), 1) << out << err;
  EXPECT_NE(err.find("publishes Health but no samples"), std::string::npos) << err;
  EXPECT_NE(err.find("publish.samples: true"), std::string::npos) << err;
  EXPECT_EQ(daemon_.stop(30.0), 0) << daemon_log();
  // AND without a daemon: exit 2; an unwritable prefix: exit 3
  EXPECT_EQ(ctl(config, "--timeout 1 record -o '" + path("none") + "'", out, err), 2) << out << err;
  EXPECT_NE(err.find("is twinspind running?"), std::string::npos) << err;
  EXPECT_EQ(ctl(config, "--timeout 1 record -o '" + path("no/such/dir/x") + "'", out, err), 3) << out << err;
  EXPECT_NE(err.find("no/such/dir/x.samples.csv"), std::string::npos) << err;
}

TEST(RecorderGaps, ASequenceJumpIsCountedLostAndASampleGoingBackIsNotWritten) {
  const std::string prefix = (std::filesystem::temp_directory_path() / fmt::format("rec_{}", ::getpid())).string();
  ctl::Recorder rec(prefix);
  SyncedSample s;
  for (const std::uint64_t seq : {10u, 11u, 12u, 15u, 16u, 3u, 17u}) {
    s.t = 0.002 * static_cast<double>(seq);
    rec.sample(bus::to_sample(s, 0, seq));
  }
  rec.close();
  EXPECT_EQ(rec.stats().samples, 6u);
  EXPECT_EQ(rec.stats().lost, 2u);  // 13 and 14
  EXPECT_EQ(rec.stats().gaps, 1u);
  EXPECT_EQ(rec.stats().out_of_order, 1u);
  EXPECT_EQ(rec.stats().first_seq, 10u);
  EXPECT_NE(rec.summary().find("2 samples LOST in 1 gaps (the first at t 0.030 s)"), std::string::npos)
      << rec.summary();
  EXPECT_EQ(csv::read_all_samples(prefix + ".samples.csv").size(), 6u);
  std::filesystem::remove(prefix + ".samples.csv");
  std::filesystem::remove(prefix + ".gnss.csv");
}
