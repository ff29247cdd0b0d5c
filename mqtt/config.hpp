// [mqtt] of graspd.toml: the broker graspd publishes its rig's predictions, frames, status and session events to
// (docs/mqtt.md). Off by default; daemon/config.cpp reads and validates it, naming the key on any error.
#pragma once

#include <cstdint>
#include <string>

namespace graspd::mqtt {

struct MqttConfig {
  bool enabled = false;
  std::string host = "127.0.0.1";
  std::uint16_t port = 1883;
  std::string rig;                  // the topic's <rig>: required when enabled; no '/', '+', '#'
  std::string client_id;            // "" = "graspd-<rig>"
  std::uint32_t keepalive_s = 10;   // the broker publishes the last will after 1.5 x this without traffic
  std::string username;             // "" = anonymous
  std::string password_file;        // its first line is the password (needs username)
  std::string password;             // read from password_file
  std::string tls_ca;               // CA file: TLS on when set
  std::string tls_cert;             // client certificate and key (both or neither; need tls_ca)
  std::string tls_key;
  std::uint32_t queue_size = 1024;  // events held while the broker is slow or away; the oldest is dropped
};

// The topics of a rig (docs/mqtt.md).
inline std::string topic(const MqttConfig& c, const char* leaf) { return "graspd/" + c.rig + "/" + leaf; }

}  // namespace graspd::mqtt
