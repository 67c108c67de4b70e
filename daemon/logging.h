// spdlog loggers per subsystem ("main", "sensor", "motor", "fusion", "bus") sharing one
// sink: the journal (sd_journal_send, with priorities) when systemd started us
// (JOURNAL_STREAM is set), else a file when configured, else stderr.
#pragma once

#include <memory>
#include <string>

#include <spdlog/sinks/dist_sink.h>
#include <spdlog/spdlog.h>

#include "daemon/config.h"

namespace twinspin::daemon {

class Logging {
 public:
  /// Throws ConfigError naming logging.file when the file cannot be opened.
  explicit Logging(const LoggingConfig& config);
  /// SIGHUP: reopen the log file and apply a new level. Throws ConfigError naming
  /// logging.file when the file cannot be opened; the log then goes where it went.
  void reopen(const LoggingConfig& config);
  std::shared_ptr<spdlog::logger> get(const std::string& subsystem);
  [[nodiscard]] const char* destination() const { return destination_; }

 private:
  void install(const LoggingConfig& config);
  std::shared_ptr<spdlog::sinks::dist_sink_mt> dist_;
  const char* destination_ = "stderr";
};

}  // namespace twinspin::daemon
