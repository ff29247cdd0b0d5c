// graspd.toml: the daemon's configuration (devices, listeners, limits, queues, files), validated on load.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "capture/device_config.hpp"
#include "mqtt/config.hpp"

namespace graspd::daemon {

inline constexpr const char* kDefaultConfigPath = "/etc/graspd/graspd.toml";

enum class QueuePolicy { latest_only, queue_drop_oldest, disconnect_when_slow };

using DeviceConfig = capture::DeviceConfig;  // a [[device]] entry

struct UnixListenerConfig {
  bool enabled = true;
  std::string path = "/run/graspd/graspd.sock";
  std::uint32_t mode = 0660;
  std::string group = "graspd";      // applied when the group exists; empty = leave the process's group
};

struct TcpListenerConfig {
  bool enabled = true;
  std::string address = "127.0.0.1";
  std::uint16_t port = 7390;
  bool allow_remote = false;         // a non-loopback address is refused unless this is true
};

struct QueueConfig {
  QueuePolicy policy = QueuePolicy::queue_drop_oldest;
  std::uint32_t size = 64;           // default queue for QUEUE_DROP_OLDEST / DISCONNECT_WHEN_SLOW
  std::uint32_t max_size = 4096;     // the largest queue a client may ask for
};

struct Config {
  std::string server_name = "graspd";
  std::string log_level = "info";
  std::uint32_t max_clients = 256;
  std::uint32_t max_message_bytes = 1u << 20;
  std::uint32_t send_buffer_bytes = 0;  // SO_SNDBUF per client; 0 = the kernel's default
  std::uint32_t delivery_threads = 0;   // threads that write to clients; 0 = cores - 1 (at least 1, at most 4)
  bool io_uring = true;                 // an event's writes to a thread's clients in one io_uring call, if allowed
  // How long a client may leave its replies unread once 256 wait in graspd (graspd has stopped reading its
  // requests), and how long a closing client has to read up to its Error, before the connection is closed.
  std::uint32_t slow_client_grace_ms = 30000;
  std::uint32_t frame_timeout_ms = 10000;  // a frame begun must arrive whole by then (the client is stalled)
  std::string token;                    // control over TCP needs it; empty = no control over TCP
  UnixListenerConfig unix_listener;
  TcpListenerConfig tcp_listener;
  QueueConfig queue;
  std::string tree_path;                // move tree loaded at start; empty = none
  std::string clips_dir = "/var/lib/graspd/clips";  // [recorder] clips_dir (files.clips_dir is the old name)
  std::string subject_path;             // subject file; empty = none
  std::vector<DeviceConfig> devices;
  mqtt::MqttConfig mqtt;                // [mqtt]: publishing to a broker (docs/mqtt.md); off by default
};

// Parses TOML text. Throws ConfigError naming the key (and the source's line) on any problem. `origin` names the
// file in messages. token_file is read relative to the working directory.
Config parse_config(const std::string& text, const std::string& origin = "graspd.toml");
Config load_config(const std::filesystem::path& path);

struct ConfigError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// What a valid configuration will not do that its author likely meant it to, one line each naming the key:
// [[device]] entries or files.tree without files.subject (no device pipeline runs, so they are ignored), and a
// listen.unix.group other than the default "graspd" that does not exist on this host (the default missing is
// normal on a development machine: not reported). graspd logs each at warn, at start and with --check-config.
std::vector<std::string> config_warnings(const Config& config);

const char* to_string(QueuePolicy policy);
bool is_loopback_address(const std::string& address);

}  // namespace graspd::daemon
