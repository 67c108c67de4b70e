#include "daemon/logging.h"

#include <cstdlib>

#include <fmt/format.h>
#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/dist_sink.h>
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/sinks/systemd_sink.h>

namespace twinspin::daemon {

Logging::Logging(const LoggingConfig& config) : dist_(std::make_shared<spdlog::sinks::dist_sink_mt>()) {
  install(config);
}

void Logging::install(const LoggingConfig& config) {
  spdlog::sink_ptr sink;
  if (std::getenv("JOURNAL_STREAM") != nullptr) {
    sink = std::make_shared<spdlog::sinks::systemd_sink_mt>("twinspind");
    sink->set_pattern("%n: %v");  // the journal stamps time and priority itself
    destination_ = "journal";
  } else if (!config.file.empty()) {
    try {
      sink = std::make_shared<spdlog::sinks::basic_file_sink_mt>(config.file);
    } catch (const spdlog::spdlog_ex& e) {  // the old sink stays
      throw ConfigError(fmt::format("logging.file '{}': cannot open for appending: {}", config.file, e.what()));
    }
    sink->set_pattern("%Y-%m-%d %H:%M:%S.%e %l %n: %v");
    destination_ = "file";
  } else {
    sink = std::make_shared<spdlog::sinks::stderr_sink_mt>();
    sink->set_pattern("%H:%M:%S.%e %l %n: %v");
    destination_ = "stderr";
  }
  dist_->set_sinks({sink});
  spdlog::set_level(spdlog::level::from_str(config.level));
  spdlog::apply_all(
      [&](const std::shared_ptr<spdlog::logger>& l) { l->set_level(spdlog::level::from_str(config.level)); });
}

void Logging::reopen(const LoggingConfig& config) { install(config); }

std::shared_ptr<spdlog::logger> Logging::get(const std::string& subsystem) {
  if (auto existing = spdlog::get(subsystem)) return existing;
  auto logger = std::make_shared<spdlog::logger>(subsystem, dist_);
  logger->set_level(spdlog::get_level());
  logger->flush_on(spdlog::level::info);
  spdlog::register_logger(logger);
  return logger;
}

}  // namespace twinspin::daemon
