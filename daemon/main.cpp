// graspd: the capture daemon's entry point. Loads graspd.toml, serves the graspd.v1 protocol, talks to systemd.
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include <CLI/CLI.hpp>
#include <asio.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "core/version.hpp"
#include "daemon/config.hpp"
#include "daemon/server.hpp"
#include "daemon/systemd_glue.hpp"

namespace {

using namespace graspd;

void print_config(const daemon::Config& c) {
  std::cout << "server.name = " << c.server_name << "\nserver.log_level = " << c.log_level
            << "\nserver.max_clients = " << c.max_clients << "\nserver.max_message_bytes = " << c.max_message_bytes
            << "\nserver.token = " << (c.token.empty() ? "(none: no control over TCP)" : "(set)")
            << "\nlisten.unix = " << (c.unix_listener.enabled ? c.unix_listener.path : "(disabled)")
            << "\nlisten.tcp = "
            << (c.tcp_listener.enabled ? c.tcp_listener.address + ":" + std::to_string(c.tcp_listener.port) : "(disabled)")
            << "\nqueue = " << daemon::to_string(c.queue.policy) << " size " << c.queue.size << " max "
            << c.queue.max_size << "\nfiles.clips_dir = " << c.clips_dir << "\n";
  for (const auto& d : c.devices) std::cout << "device " << d.name << " (" << d.kind << ") = " << d.selector() << "\n";
}

int serve(const daemon::Config& config) {
  daemon::NoPipelineControlHandler control;
  daemon::Server server(config, control);
  if (auto s = server.start(); !s) {
    spdlog::critical("{}", s.error().message);
    return 1;
  }
  asio::signal_set signals(server.io(), SIGINT, SIGTERM);
  signals.async_wait([&server](const asio::error_code& ec, int sig) {
    if (ec) return;
    spdlog::info("signal {}: stopping", sig);
    (void)daemon::sd_notify("STOPPING=1");
    server.stop();
  });
  if (auto iv = daemon::watchdog_interval_ns()) server.enable_watchdog(*iv);
  std::string where;
  for (const auto& l : server.listening_on()) where += (where.empty() ? "" : ", ") + l;
  if (auto r = daemon::sd_notify("READY=1\nSTATUS=serving on " + where + "; no device pipeline attached"); !r) {
    spdlog::warn("{}", r.error().message);
  }
  spdlog::info("graspd {} serving on {}; no device pipeline is attached in this build", core::kVersion, where);
  server.run();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "graspd: the grasp capture daemon. Serves the graspd.v1 protocol (protocol/graspd/v1/graspd.proto) on a Unix "
      "socket and on TCP, or on the sockets systemd passes (graspd.socket), with sd_notify READY/STATUS/WATCHDOG.\n"
      "This build serves the protocol only: the device pipeline (drivers -> fusion -> matcher -> recorder) is not "
      "wired in yet, so clients get Hello with the configured devices as OFFLINE, no predictions, and control "
      "requests are answered NOT_AVAILABLE."};
  std::string config_path = daemon::kDefaultConfigPath;
  std::string log_level;
  bool check = false;
  app.add_option("-c,--config", config_path,
                 "configuration file (see graspd.toml.example); when the default is absent, the defaults apply")->capture_default_str();
  app.add_option("--log-level", log_level, "overrides server.log_level: trace|debug|info|warn|error|critical|off");
  app.add_flag("--check-config", check, "load and validate the configuration, print it, and exit");
  app.set_version_flag("--version", std::string("graspd ") + graspd::core::kVersion);
  CLI11_PARSE(app, argc, argv);

  spdlog::set_default_logger(spdlog::stderr_color_mt("graspd"));
  spdlog::set_pattern(std::getenv("INVOCATION_ID") ? "%l: %v" : "%H:%M:%S.%e %l: %v");  // journald adds the time
  graspd::daemon::Config config;
  try {
    if (config_path == graspd::daemon::kDefaultConfigPath && !std::filesystem::exists(config_path)) {
      spdlog::info("{} does not exist: running with the defaults of graspd.toml.example", config_path);
    } else {
      config = graspd::daemon::load_config(config_path);
    }
  } catch (const graspd::daemon::ConfigError& e) {
    std::cerr << "graspd: " << e.what() << "\n";
    return 2;
  }
  if (!log_level.empty()) config.log_level = log_level;
  const auto level = spdlog::level::from_str(config.log_level);
  if (level == spdlog::level::off && config.log_level != "off") {
    std::cerr << "graspd: --log-level: '" << config.log_level << "' is not a level\n";
    return 2;
  }
  spdlog::set_level(level);
  if (check) {
    print_config(config);
    return 0;
  }
  return serve(config);
}
