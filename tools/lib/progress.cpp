#include "tools/lib/progress.h"

#include <cstdio>

#include <unistd.h>

namespace twinspin::tools {

std::size_t count_lines_if_terminal(const std::string& path) {
  if (isatty(STDERR_FILENO) != 1) return 0;
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) return 0;
  std::size_t lines = 0;
  char buf[1 << 16];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0)
    for (std::size_t i = 0; i < n; ++i) lines += static_cast<std::size_t>(buf[i] == '\n');
  std::fclose(f);
  return lines;
}

Progress::Progress(std::string label, double total)
    : label_(std::move(label)), total_(total), enabled_(isatty(STDERR_FILENO) == 1) {}

Progress::~Progress() { finish(); }

void Progress::update(double done) {
  if (!enabled_ || finished_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_ < std::chrono::milliseconds(200)) return;
  last_ = now;
  const double pct = total_ > 0.0 ? 100.0 * done / total_ : 0.0;
  std::fprintf(stderr, "\r%s: %5.1f %%", label_.c_str(), pct);
  std::fflush(stderr);
}

void Progress::finish() {
  if (!enabled_ || finished_) return;
  finished_ = true;
  std::fprintf(stderr, "\r\033[K");
  std::fflush(stderr);
}

}  // namespace twinspin::tools
