#include "daemon/client/command_client.h"

#include <chrono>
#include <thread>

#include <fmt/format.h>
#include <unistd.h>

#include "daemon/bus/printable.h"
#include "daemon/bus/security.h"

namespace twinspin::client {

Reply send_command(const bus::BusOptions& o, const Command& c, double timeout_s, const std::function<bool()>& stop,
                   const std::string& client_name) {
  using Clock = std::chrono::steady_clock;
  Reply out;
  const auto stopped = [&] { return stop && stop(); };
  // The client's identity, before DDS (whose error would not name the file).
  out.problems = bus::unreadable_files(o.security, o.security.ctl, "ctl_");
  if (!out.problems.empty()) {
    out.outcome = Reply::Outcome::kUnreadableIdentity;
    return out;
  }
  bus::CommandDomain cmd(o, o.security.ctl);
  out.topic = cmd.names.command;
  bus::Writer<twinspin_bus_Command> writer(cmd.participant(), cmd.command(), bus::kCommandQos);
  bus::Reader<twinspin_bus_CommandReply> reader(cmd.participant(), cmd.reply(), bus::kCommandQos);
  const auto deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_s));
  const auto expired = [&] { return Clock::now() >= deadline; };
  while ((writer.matched() == 0 || reader.matched() == 0) && !expired() && !stopped())
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  if (writer.matched() == 0 || reader.matched() == 0) {
    out.outcome = Reply::Outcome::kNoDaemon;
    return out;
  }
  // Commands and replies are transient-local (bus::kCommandQos): the daemon's side of the
  // discovery may still be under way; its reader and writer catch up with both.
  char host[64] = "host";
  gethostname(host, sizeof host - 1);
  const std::string client = fmt::format("{}@{}:{}", client_name, host, getpid());
  const auto request_id = static_cast<std::uint64_t>(Clock::now().time_since_epoch().count());
  twinspin_bus_Command m{};
  m.request_id = request_id;
  // The C type has char* fields; dds_write only reads them.
  m.client = const_cast<char*>(client.c_str());  // NOLINT(cppcoreguidelines-pro-type-const-cast)
  m.name = const_cast<char*>(c.name.c_str());    // NOLINT(cppcoreguidelines-pro-type-const-cast)
  m.has_heading = c.heading.has_value();
  m.heading_rad = c.heading.value_or(0.0);
  m.duration_s = c.duration_s;
  m.table_rate = c.table_rate;
  writer.write(m);
  bool replied = false;
  bus::WaitSet ws(cmd.participant());
  ws.attach(reader);
  while (!replied && !expired() && !stopped()) {
    ws.wait(DDS_MSECS(100));
    reader.take([&](const twinspin_bus_CommandReply& r) {
      if (replied || r.request_id != request_id || r.client == nullptr || client != r.client) return;
      // Written by another process: kept with control characters escaped.
      out.reason = bus::printable(r.reason != nullptr ? r.reason : "");
      out.mode = r.mode;
      out.outcome = r.accepted ? Reply::Outcome::kAccepted : Reply::Outcome::kRefused;
      replied = true;
    });
  }
  if (!replied) out.outcome = Reply::Outcome::kNoReply;
  return out;
}

}  // namespace twinspin::client
