// The command intake's guard (daemon/command_guard.h): a per-sender rate limit with a
// burst, answered refusals only at the rate, and repeated request ids recognised.
#include <gtest/gtest.h>

#include "daemon/command_guard.h"

using namespace twinspin::daemon;
using Verdict = CommandGuard::Verdict;

namespace {
constexpr std::int64_t kMs = 1'000'000;
}

TEST(CommandGuard, ABurstRunsThenTheRateLimitRefusesAndAnswersOnlyTheFirstRefusal) {
  // GIVEN a guard allowing 5 commands/s with a burst of 3
  CommandGuard g({5.0, 3.0, 16, 8});
  // WHEN one sender sends 10 new requests at the same instant
  int run = 0, limited = 0, dropped = 0;
  for (std::uint64_t id = 1; id <= 10; ++id) {
    switch (g.admit(7, "c", id, 1000 * kMs)) {
      case Verdict::kRun: ++run; break;
      case Verdict::kRateLimited: ++limited; break;
      case Verdict::kDropped: ++dropped; break;
      case Verdict::kRepeat: ADD_FAILURE() << "new ids are not repeats"; break;
    }
  }
  // THEN the burst runs, one refusal is answered, the rest are dropped, all counted
  EXPECT_EQ(run, 3);
  EXPECT_EQ(limited, 1);
  EXPECT_EQ(dropped, 6);
  EXPECT_EQ(g.rate_limited(), 7u);
  EXPECT_NE(g.rate_limit_reason().find("rate limit"), std::string::npos);
  // AND after 200 ms (one token at 5/s) one more runs, and one more refusal is answered
  EXPECT_EQ(g.admit(7, "c", 11, 1200 * kMs), Verdict::kRun);
  EXPECT_EQ(g.admit(7, "c", 12, 1200 * kMs), Verdict::kRateLimited);
  EXPECT_EQ(g.admit(7, "c", 13, 1200 * kMs), Verdict::kDropped);
  // AND another sender has a bucket of its own, whatever client name it writes
  EXPECT_EQ(g.admit(8, "c", 100, 1400 * kMs), Verdict::kRun);
}

TEST(CommandGuard, ASustainedRateAtTheLimitIsNeverRefused) {
  CommandGuard g({5.0, 1.0, 16, 8});
  for (std::uint64_t i = 0; i < 100; ++i) {
    ASSERT_EQ(g.admit(1, "c", i, static_cast<std::int64_t>(i) * 200 * kMs), Verdict::kRun) << i;
  }
  EXPECT_EQ(g.rate_limited(), 0u);
}

TEST(CommandGuard, ARepeatedRequestIdIsAnsweredFromTheRememberedReply) {
  CommandGuard g({100.0, 100.0, 2, 8});
  EXPECT_EQ(g.admit(1, "ctl@a", 42, 0), Verdict::kRun);
  g.remember("ctl@a", 42, {true, "alignment started"});
  // The same id from the same client (any sender: a retry comes from a new writer) is a repeat.
  EXPECT_EQ(g.admit(2, "ctl@a", 42, kMs), Verdict::kRepeat);
  const RememberedReply* r = g.repeat_of("ctl@a", 42);
  ASSERT_NE(r, nullptr);
  EXPECT_TRUE(r->accepted);
  EXPECT_EQ(r->reason, "alignment started");
  EXPECT_EQ(g.repeats(), 1u);
  // The same id from another client is a new request.
  EXPECT_EQ(g.admit(1, "ctl@b", 42, 2 * kMs), Verdict::kRun);
  // Only `remembered` (2) replies are kept: the oldest goes.
  g.remember("ctl@b", 42, {false, "x"});
  g.remember("ctl@a", 43, {false, "y"});
  EXPECT_EQ(g.repeat_of("ctl@a", 42), nullptr);
  EXPECT_NE(g.repeat_of("ctl@b", 42), nullptr);
  EXPECT_NE(g.repeat_of("ctl@a", 43), nullptr);
}

TEST(CommandGuard, ManySendersAreBoundedAndAClockGoingBackRefillsNothing) {
  CommandGuard g({1.0, 1.0, 4, 4});
  for (std::uint64_t s = 0; s < 1000; ++s) EXPECT_EQ(g.admit(s, "c", s, 0), Verdict::kRun);
  // Sender 999 spent its token; a clock going back gives none back.
  EXPECT_NE(g.admit(999, "c", 5000, -1000 * kMs), Verdict::kRun);
}
