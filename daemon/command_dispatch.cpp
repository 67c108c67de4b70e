#include "daemon/command_dispatch.h"

namespace twinspin::daemon {

CommandOutcome dispatch_command(const twinspin_bus_Command& c, std::uint64_t sender, std::int64_t now_ns,
                                CommandGuard& guard, FusionCore& core) {
  CommandOutcome o;
  o.intake = take_command(c);
  o.verdict = guard.admit(sender, o.intake.client, c.request_id, now_ns);
  switch (o.verdict) {
    case CommandGuard::Verdict::kDropped: return o;
    case CommandGuard::Verdict::kRateLimited: o.reason = guard.rate_limit_reason(); return o;
    case CommandGuard::Verdict::kRepeat: {
      const RememberedReply* r = guard.repeat_of(o.intake.client, c.request_id);
      o.accepted = r->accepted;
      o.reason = "repeated request id, not run again: " + r->reason;
      return o;
    }
    case CommandGuard::Verdict::kRun: break;
  }
  if (!o.intake.refusal.empty()) {
    o.reason = o.intake.refusal;
  } else {
    const CommandResult r = core.command(o.intake.request);
    o.accepted = r.accepted;
    o.reason = r.reason;
  }
  guard.remember(o.intake.client, c.request_id, {o.accepted, o.reason});
  return o;
}

}  // namespace twinspin::daemon
