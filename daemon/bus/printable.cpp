#include "daemon/bus/printable.h"

#include <fmt/format.h>

namespace twinspin::bus {

std::string printable(std::string_view text, std::size_t max_bytes) {
  const bool cut = max_bytes > 0 && text.size() > max_bytes;
  if (cut) text = text.substr(0, max_bytes);
  std::string out;
  out.reserve(text.size());
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '\\') {
      out += "\\\\";
    } else if (c >= 0x20 && c < 0x7f) {
      out += ch;
    } else {
      out += fmt::format("\\x{:02x}", c);
    }
  }
  if (cut) out += "...";
  return out;
}

}  // namespace twinspin::bus
