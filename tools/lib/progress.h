// Progress on a terminal for long work; silent when stderr is not a terminal.
#pragma once

#include <chrono>
#include <cstddef>
#include <string>

namespace twinspin::tools {

/// Number of lines in a file when stderr is a terminal (to size a progress bar), else 0.
std::size_t count_lines_if_terminal(const std::string& path);

class Progress {
 public:
  /// label: what is being done; total: the amount of work (any unit).
  Progress(std::string label, double total);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  /// Report that `done` of `total` is done; redraws at most every 0.2 s.
  void update(double done);
  /// Clear the progress line.
  void finish();

 private:
  std::string label_;
  double total_;
  bool enabled_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point last_;
};

}  // namespace twinspin::tools
