// Text from the bus shown to a person (a reply's reason in twinspinctl, a client name in
// the daemon's log): other processes wrote it, so it may hold terminal escape sequences.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace twinspin::bus {

/// `text` with every byte that is not printable ASCII (control characters such as ESC,
/// DEL, and any byte >= 0x80) written as \xNN and '\' as "\\"; cut after `max_bytes` input
/// bytes with "..." appended (0: no limit).
std::string printable(std::string_view text, std::size_t max_bytes = 0);

}  // namespace twinspin::bus
