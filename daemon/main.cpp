// graspd: the capture daemon's entry point. Loads graspd.toml, serves the graspd.v1 protocol, talks to systemd.
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>

#include <CLI/CLI.hpp>
#include <asio.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "core/version.hpp"
#include "daemon/config.hpp"
#include "daemon/config_files.hpp"
#include "daemon/control.hpp"
#include "daemon/pipeline_host.hpp"
#include "daemon/server.hpp"
#include "daemon/systemd_glue.hpp"
#include "mqtt/publisher.hpp"

namespace {

using namespace graspd;

void print_config(const daemon::Config& c) {
  std::cout << "server.name = " << c.server_name << "\nserver.log_level = " << c.log_level
            << "\nserver.max_clients = " << c.max_clients << "\nserver.max_message_bytes = " << c.max_message_bytes
            << "\nserver.delivery_threads = "
            << (c.delivery_threads ? std::to_string(c.delivery_threads) : "0 (one per core but one)")
            << "\nserver.io_uring = " << (c.io_uring ? "true" : "false")
            << "\nserver.slow_client_grace_ms = " << c.slow_client_grace_ms
            << "\nserver.frame_timeout_ms = " << c.frame_timeout_ms << "\nserver.token = " << (c.token.empty() ? "(none: no control over TCP)" : "(set)")
            << "\nlisten.unix = " << (c.unix_listener.enabled ? c.unix_listener.path : "(disabled)")
            << "\nlisten.tcp = "
            << (c.tcp_listener.enabled ? c.tcp_listener.address + ":" + std::to_string(c.tcp_listener.port) : "(disabled)")
            << "\nqueue = " << daemon::to_string(c.queue.policy) << " size " << c.queue.size << " max "
            << c.queue.max_size << "\nrecorder.clips_dir = " << c.clips_dir << "\n";
  const auto& m = c.mqtt;
  if (!m.enabled) {
    std::cout << "mqtt = (disabled)\n";
  } else {
    std::cout << "mqtt = " << m.host << ":" << m.port << " rig " << m.rig << " as "
              << (m.client_id.empty() ? "graspd-" + m.rig : m.client_id) << ", keepalive " << m.keepalive_s
              << " s, queue " << m.queue_size << ", " << (m.username.empty() ? "anonymous" : "user " + m.username)
              << (m.tls_ca.empty() ? ", no TLS" : ", TLS (CA " + m.tls_ca + ")") << "\n";
  }
  for (const auto& d : c.devices) {
    std::cout << "device " << d.name << " (" << d.kind << ") = " << d.selector() << "\n";  // "can can0" over CAN
  }
}

struct PipelineFlags {
  double switch_margin = 0.05;
  double blend_ms = 150.0;
  double threshold = -1.0;
  double fuse_delay_ms = 0.0;
};

int serve(const daemon::Config& config, const PipelineFlags& flags) {
  daemon::ControlRouter control;
  daemon::ServerOptions server_options;
  server_options.partial_frame_timeout_ns = static_cast<core::Nanos>(config.frame_timeout_ms) * core::kNsPerMs;
  daemon::Server server(config, control, server_options);
  if (auto s = server.start(); !s) {
    spdlog::critical("{}", s.error().message);
    return 1;
  }
  // With [mqtt] on, the publisher connects now (with or without a device pipeline) and is one of its sinks.
  std::unique_ptr<mqtt::Publisher> publisher;
  if (config.mqtt.enabled) {
    mqtt::PublisherInfo info;
    info.server_name = config.server_name;
    for (const auto& d : config.devices) info.device_names.push_back(d.name);
    auto p = mqtt::Publisher::start(config.mqtt, std::move(info));
    if (!p) {
      spdlog::critical("{}", p.error().message);
      return 1;
    }
    publisher = std::move(*p);
  }
  // The device pipeline runs when the configuration names a subject; without one graspd serves the protocol only.
  std::unique_ptr<daemon::PipelineHost> pipeline;
  std::string mode = "no device pipeline (files.subject is not set)";
  if (!config.subject_path.empty()) {
    capture::PipelineOptions po;
    po.live.switch_margin = flags.switch_margin;
    po.live.blend_time_ns = static_cast<core::Nanos>(flags.blend_ms * 1e6);
    po.live.threshold = flags.threshold;
    po.fusion.fuser.max_delay_ns = static_cast<core::Nanos>(flags.fuse_delay_ms * 1e6);
    std::vector<std::pair<capture::Sink*, capture::SinkOptions>> sinks;
    if (publisher) sinks.emplace_back(publisher.get(), publisher->sink_options());
    auto host = daemon::PipelineHost::start(config, server, control, po, {}, std::move(sinks));
    if (!host) {
      spdlog::critical("{}", host.error().message);
      return 1;
    }
    pipeline = std::move(*host);
    if (publisher) {
      capture::SinkSet* set = &pipeline->sinks();
      publisher->set_queue_status([set]() -> std::optional<graspd::v1::SinkStatus> {
        for (auto& s : set->status()) {
          if (s.name() == "mqtt") return s;
        }
        return std::nullopt;
      });
    }
    mode = "device pipeline running on " + std::to_string(config.devices.size()) + " device(s)";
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
  if (auto r = daemon::sd_notify("READY=1\nSTATUS=serving on " + where + "; " + mode); !r) {
    spdlog::warn("{}", r.error().message);
  }
  spdlog::info("graspd {} serving on {}; {}", core::kVersion, where, mode);
  server.run();
  if (publisher) publisher->release();  // its sink drains without waiting for a broker that is away
  pipeline.reset();                      // devices stop before the server goes
  publisher.reset();                     // online = false, then disconnect
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "graspd: the grasp capture daemon. Serves the graspd.v1 protocol (protocol/graspd/v1/graspd.proto) on a Unix "
      "socket and on TCP, or on the sockets systemd passes (graspd.socket), with sd_notify READY/STATUS/WATCHDOG.\n"
      "With files.subject set, the device pipeline runs: the configured glove and exoskeleton are opened (and "
      "reopened when they come back after an unplug), fused, and matched against the loaded move tree (files.tree, "
      "or LoadTree / `graspctl tree load`) for the current object (SetObject / `graspctl object set`); predictions, "
      "fused frames and device status go to subscribers. The guided recording session (SessionStart, StartTrial, "
      "StopTrial, SessionNext, RedoTrial, SessionNote, AbortSession, SessionResume) records clips of both devices' "
      "raw bytes and the fused frames under recorder.clips_dir, with SessionEvents to subscribers. Without "
      "files.subject, only the protocol is served."};
  std::string config_path = daemon::kDefaultConfigPath;
  std::string log_level;
  bool check = false;
  app.add_option("-c,--config", config_path,
                 "configuration file (see graspd.toml.example); when the default is absent, the defaults apply")->capture_default_str();
  app.add_option("--log-level", log_level, "overrides server.log_level: trace|debug|info|warn|error|critical|off");
  app.add_flag("--check-config", check,
               "load and validate the configuration, print it, read the files it names (files.subject parsed, "
               "files.tree loaded with every section verified, recorder.clips_dir writable) and exit: 0 good, 2 a "
               "configuration or file error (named with its key)");
  PipelineFlags flags;
  app.add_option("--switch-margin", flags.switch_margin,
                 "live matcher hysteresis: a new tag must be nearer by this arm distance (negative = off)")
      ->capture_default_str();
  app.add_option("--blend-ms", flags.blend_ms, "live matcher: time to cover 95% of a change of handshape")
      ->capture_default_str()->check(CLI::Range(0.0, 10000.0));
  app.add_option("--threshold", flags.threshold, "arm threshold tau of the matcher (negative = the tree's default)")
      ->capture_default_str();
  app.add_option("--fuse-delay-ms", flags.fuse_delay_ms,
                 "live frames and predictions: how long a glove sample may wait for the exoskeleton so the arm is "
                 "interpolated, not extrapolated (recorded frames always wait, capture/fusion_policy.hpp)")
      ->capture_default_str()->check(CLI::Range(0.0, 100.0));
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
  for (const auto& w : graspd::daemon::config_warnings(config)) spdlog::warn("{}", w);
  if (check) {
    print_config(config);
    const auto files = graspd::daemon::check_config_files(config);
    for (const auto& line : files.checked) std::cout << "ok: " << line << "\n";
    for (const auto& w : files.warnings) spdlog::warn("{}", w);
    for (const auto& e : files.errors) std::cerr << "graspd: " << e << "\n";
    return files.errors.empty() ? 0 : 2;
  }
  return serve(config, flags);
}
