// twinspind: the twinspin attitude daemon (issue 4; daemon/README.md).
#include <cstdio>

#include <CLI/CLI.hpp>

#include "common/guarded_main.h"
#include "daemon/config.h"
#include "daemon/embedded_config.h"
#include "daemon/service.h"

namespace {

int run(int argc, char** argv) {
  using namespace twinspin::daemon;
  CLI::App app{
      "twinspind: the twinspin attitude daemon. Reads the two IMUs and encoders (simulator, replay of a\n"
      "samples CSV, or hardware), runs the dual-IMU filter and publishes attitude, estimates, health and\n"
      "samples on Cyclone DDS (shared memory when RouDi runs, else UDP on loopback); answers commands.\n"
      "Without --config it runs the embedded simulator configuration (config/sim.yaml).\n"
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
    if (!check_path.empty()) {
      config = load_daemon_config(check_path);
      for (const auto& line : describe(config)) std::printf("%s\n", line.c_str());
      std::printf("twinspind: %s is valid\n", check_path.c_str());
      return 0;
    }
    config = config_path.empty() ? parse_daemon_config(kEmbeddedConfig, "(embedded config/sim.yaml)")
                                 : load_daemon_config(config_path);
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "twinspind: %s\n", e.what());
    return 2;
  }
  static Signals signals;
  install_signal_handlers(signals);
  return run_service(config, signals);
}

}  // namespace

int main(int argc, char** argv) { return twinspin::guarded_main("twinspind", run, argc, argv); }
