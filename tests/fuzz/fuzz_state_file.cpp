// The state file parser (daemon/state_file.h) twice per input: the bytes as they are
// (the checksum line and its refusals), and the bytes as the body of a file with a
// correct checksum line, so that the fuzzer reaches the YAML fields behind the checksum.
// The parser may only accept or refuse with a reason; an exception, a crash or undefined
// behaviour is a finding. An accepted state is saved-and-parsed again: it must read back.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include <fmt/format.h>

#include "daemon/state_file.h"

using namespace twinspin;

namespace {

constexpr const char* kRig = "fuzz-rig";
constexpr double kNow = 1.8e9;   // s since the epoch
constexpr double kMaxAge = 1e9;  // s

void check(const std::string& text) {
  const daemon::LoadResult r = daemon::parse_state(text, "fuzz.state", kRig, kNow, kMaxAge);
  if (r.state.has_value() != r.reason.empty()) std::abort();
  if (!r.state) return;
  // What was accepted reads back (the daemon saves what it loaded).
  const daemon::LoadResult again = daemon::parse_state(daemon::serialise(*r.state), "again", kRig, kNow, kMaxAge);
  if (!again.state) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  check(bytes);
  check(bytes + fmt::format("checksum: {:016x}\n", daemon::fnv1a64(bytes)));
  return 0;
}
