// twinspind: the twinspin attitude daemon (daemon/README.md).
#include <cstdio>

#include <CLI/CLI.hpp>

#include "common/guarded_main.h"
#include "daemon/bus/security.h"
#include "daemon/config.h"
#include "daemon/service.h"

namespace {

int run(int argc, char** argv) {
  using namespace twinspin::daemon;
  CLI::App app{
      "twinspind: the twinspin attitude daemon. Reads the two IMUs and encoders (simulator, replay of a\n"
      "samples CSV, or hardware), runs the dual-IMU filter and publishes attitude, estimates, health and\n"
      "samples on Cyclone DDS (shared memory when RouDi runs, else UDP on loopback); answers commands.\n"
      "Without --config it runs the embedded simulator configuration (config/sim.yaml).\n"
      "The command domain uses DDS Security (dds.security): --check-config and the start check that\n"
      "twinspind's certificate, key, permissions, CA and governance files can be read.\n"
      "Exit codes: 0 clean shutdown (SIGTERM, SIGINT, end of data), 1 failure, 2 bad config or arguments.",
      "twinspind"};
  std::string config_path, check_path;
  app.add_option("--config", config_path, "the YAML configuration (config/twinspin.yaml, config/sim.yaml)")
      ->check(CLI::ExistingFile);
  app.add_option("--check-config", check_path, "check a configuration, print its resolved values and exit");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  DaemonConfig config;
  try {
    config = !check_path.empty()   ? load_daemon_config(check_path)
             : config_path.empty() ? embedded_daemon_config()
                                   : load_daemon_config(config_path);
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "twinspind: %s\n", e.what());
    return 2;
  }
  if (!check_path.empty()) {
    for (const auto& line : describe(config)) std::printf("%s\n", line.c_str());
  }
  // The daemon's security files, before DDS (whose error would not name the file).
  const auto unreadable = twinspin::bus::unreadable_files(config.dds.security, config.dds.security.daemon, "");
  for (const auto& line : unreadable) std::fprintf(stderr, "twinspind: %s: %s\n", config.source.c_str(), line.c_str());
  if (!unreadable.empty()) {
    std::fprintf(stderr,
                 "twinspind: make them with tools/make-dds-certs.sh DIR (or set dds.security.enabled: false)\n");
    return 2;
  }
  if (!check_path.empty()) {
    std::printf("twinspind: %s is valid\n", check_path.c_str());
    return 0;
  }
  static Signals signals;
  install_signal_handlers(signals);
  return run_service(config, signals);
}

}  // namespace

int main(int argc, char** argv) { return twinspin::guarded_main("twinspind", run, argc, argv); }
