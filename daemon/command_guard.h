// What the fusion thread does with a Command before running it, without DDS or threads (so
// it can be tested and fuzzed alone):
//  * a per-sender token bucket (rate_hz sustained, burst at once): beyond it the command is
//    not run; the first refusals of a flood are answered "rate limit", the rest dropped
//    silently (answering each would cost the fusion thread as much as running it);
//  * idempotency by (client, request_id): a repeated request is answered with the reply
//    it got the first time, and not run again (the last `remembered` replies are kept).
// The sender is the writer's instance handle (DDS sample info), which a client cannot
// change by writing another client name.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

namespace twinspin::daemon {

struct CommandLimits {
  double rate_hz = 5.0;          // commands/s per sender, sustained
  double burst = 20.0;           // commands at once per sender
  std::size_t remembered = 256;  // replies kept for repeated request ids
  std::size_t senders = 64;      // senders tracked; the longest idle is forgotten beyond
};

/// The part of a reply a repeated request gets again.
struct RememberedReply {
  bool accepted = false;
  std::string reason;
};

class CommandGuard {
 public:
  enum class Verdict {
    kRun,          // new request: run it, then remember() its reply
    kRepeat,       // seen before: answer with *repeat_of(), do not run
    kRateLimited,  // over the sender's rate: answer rate_limit_reason(), do not run
    kDropped,      // over the rate, refusal already answered recently: no reply
  };

  explicit CommandGuard(const CommandLimits& limits);

  /// Judges one command received at now_ns (CLOCK_MONOTONIC).
  Verdict admit(std::uint64_t sender, const std::string& client, std::uint64_t request_id, std::int64_t now_ns);
  /// The reply a kRepeat verdict answers with (valid until the next call).
  [[nodiscard]] const RememberedReply* repeat_of(const std::string& client, std::uint64_t request_id) const;
  /// Keeps the reply of a command that ran (the oldest goes beyond `remembered`).
  void remember(const std::string& client, std::uint64_t request_id, RememberedReply reply);
  [[nodiscard]] std::string rate_limit_reason() const;

  [[nodiscard]] std::uint64_t repeats() const { return repeats_; }
  [[nodiscard]] std::uint64_t rate_limited() const { return rate_limited_; }  // answered + dropped

 private:
  struct Bucket {
    double tokens = 0.0;          // commands it may send now
    double refusal_tokens = 0.0;  // "rate limit" answers it may get now
    std::int64_t last_ns = 0;
  };
  struct Entry {
    std::string client;
    std::uint64_t request_id = 0;
    RememberedReply reply;
  };
  Bucket& bucket(std::uint64_t sender, std::int64_t now_ns);

  CommandLimits limits_;
  std::unordered_map<std::uint64_t, Bucket> buckets_;
  std::vector<Entry> remembered_;  // a ring of limits_.remembered entries
  std::size_t next_ = 0;
  std::uint64_t repeats_ = 0, rate_limited_ = 0;
};

}  // namespace twinspin::daemon
