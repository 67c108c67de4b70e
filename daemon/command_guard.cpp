#include "daemon/command_guard.h"

#include <algorithm>

#include <fmt/format.h>

namespace twinspin::daemon {

CommandGuard::CommandGuard(const CommandLimits& limits) : limits_(limits) {
  limits_.remembered = std::max<std::size_t>(limits_.remembered, 1);
  limits_.senders = std::max<std::size_t>(limits_.senders, 1);
  remembered_.reserve(limits_.remembered);
}

CommandGuard::Bucket& CommandGuard::bucket(std::uint64_t sender, std::int64_t now_ns) {
  auto it = buckets_.find(sender);
  if (it == buckets_.end()) {
    if (buckets_.size() >= limits_.senders) {
      const auto idle = std::min_element(buckets_.begin(), buckets_.end(), [](const auto& a, const auto& b) {
        return a.second.last_ns < b.second.last_ns;
      });
      buckets_.erase(idle);
    }
    it = buckets_.emplace(sender, Bucket{limits_.burst, 1.0, now_ns}).first;
  }
  Bucket& b = it->second;
  // Refill by the time since the sender's last command (a clock going back refills nothing).
  const double dt = static_cast<double>(std::max<std::int64_t>(now_ns - b.last_ns, 0)) * 1e-9;
  b.tokens = std::min(limits_.burst, b.tokens + dt * limits_.rate_hz);
  b.refusal_tokens = std::min(1.0, b.refusal_tokens + dt * limits_.rate_hz);
  b.last_ns = std::max(b.last_ns, now_ns);
  return b;
}

CommandGuard::Verdict CommandGuard::admit(std::uint64_t sender, const std::string& client, std::uint64_t request_id,
                                          std::int64_t now_ns) {
  Bucket& b = bucket(sender, now_ns);
  if (b.tokens < 1.0) {
    ++rate_limited_;
    if (b.refusal_tokens < 1.0) return Verdict::kDropped;
    b.refusal_tokens -= 1.0;
    return Verdict::kRateLimited;
  }
  b.tokens -= 1.0;
  if (repeat_of(client, request_id) != nullptr) {
    ++repeats_;
    return Verdict::kRepeat;
  }
  return Verdict::kRun;
}

const RememberedReply* CommandGuard::repeat_of(const std::string& client, std::uint64_t request_id) const {
  for (const Entry& e : remembered_) {
    if (e.request_id == request_id && e.client == client) return &e.reply;
  }
  return nullptr;
}

void CommandGuard::remember(const std::string& client, std::uint64_t request_id, RememberedReply reply) {
  Entry e{client, request_id, std::move(reply)};
  if (remembered_.size() < limits_.remembered) {
    remembered_.push_back(std::move(e));
    return;
  }
  remembered_[next_] = std::move(e);
  next_ = (next_ + 1) % limits_.remembered;
}

std::string CommandGuard::rate_limit_reason() const {
  return fmt::format("rate limit: more than {:.4g} commands/s (burst {:.4g}) from this client; not run",
                     limits_.rate_hz, limits_.burst);
}

}  // namespace twinspin::daemon
