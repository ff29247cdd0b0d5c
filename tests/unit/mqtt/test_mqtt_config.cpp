// [mqtt] of graspd.toml: off by default, every key read, and every error names its key.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "daemon/config.hpp"

namespace graspd::daemon {
namespace {

std::string error_of(const std::string& text) {
  try {
    parse_config(text, "test.toml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

std::string temp_file(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / (name + "-" + std::to_string(::getpid()));
  std::ofstream(p) << text;
  return p.string();
}

TEST(MqttConfig, OffByDefaultAndInTheExample) {
  EXPECT_FALSE(parse_config("").mqtt.enabled);
  const auto c = load_config(GRASPD_SOURCE_DIR "/daemon/graspd.toml.example");
  EXPECT_FALSE(c.mqtt.enabled);
  EXPECT_EQ(c.mqtt.port, 1883);
}

TEST(MqttConfig, ReadsEveryKey) {
  const auto pw = temp_file("mqtt-pw", "s3cret\nignored\n");
  const auto ca = temp_file("mqtt-ca", "not parsed here");
  const auto c = parse_config("[mqtt]\nenabled = true\nhost = \"broker.lab\"\nport = 8883\nrig = \"rig-2\"\n"
                              "client_id = \"graspd-rig2-a\"\nkeepalive_s = 20\nqueue_size = 256\nusername = \"rig2\"\n"
                              "password_file = \"" + pw + "\"\ntls_ca = \"" + ca + "\"\ntls_cert = \"" + ca +
                              "\"\ntls_key = \"" + ca + "\"\n");
  EXPECT_TRUE(c.mqtt.enabled);
  EXPECT_EQ(c.mqtt.host, "broker.lab");
  EXPECT_EQ(c.mqtt.port, 8883);
  EXPECT_EQ(c.mqtt.rig, "rig-2");
  EXPECT_EQ(c.mqtt.client_id, "graspd-rig2-a");
  EXPECT_EQ(c.mqtt.keepalive_s, 20u);
  EXPECT_EQ(c.mqtt.queue_size, 256u);
  EXPECT_EQ(c.mqtt.username, "rig2");
  EXPECT_EQ(c.mqtt.password, "s3cret");
  EXPECT_EQ(c.mqtt.tls_ca, ca);
  EXPECT_TRUE(config_warnings(c).empty());
  std::filesystem::remove(pw);
  std::filesystem::remove(ca);
}

TEST(MqttConfig, ErrorsNameTheKey) {
  EXPECT_NE(error_of("[mqtt]\nenabled = true\n").find("test.toml: mqtt.rig: is required with mqtt.enabled = true"),
            std::string::npos);
  EXPECT_NE(error_of("[mqtt]\nrig = \"a/b\"\n").find("mqtt.rig: 'a/b' is not 1..64 of letters"), std::string::npos);
  EXPECT_NE(error_of("[mqtt]\nrig = \"#\"\n").find("mqtt.rig:"), std::string::npos);
  EXPECT_NE(error_of("[mqtt]\nport = 0\n").find("mqtt.port: 0 is outside 1..65535"), std::string::npos);
  EXPECT_NE(error_of("[mqtt]\nhost = \"\"\n").find("mqtt.host: must not be empty"), std::string::npos);
  EXPECT_NE(error_of("[mqtt]\nkeepalive_s = 1\n").find("mqtt.keepalive_s: 1 is outside 5..3600"), std::string::npos);
  EXPECT_NE(error_of("[mqtt]\npassword_file = \"/x\"\n").find("mqtt.password_file: needs mqtt.username"), std::string::npos);
  EXPECT_NE(error_of("[mqtt]\nusername = \"u\"\npassword_file = \"/nonexistent/pw\"\n")
                .find("mqtt.password_file: cannot read /nonexistent/pw"),
            std::string::npos);
  EXPECT_NE(error_of("[mqtt]\ntls_ca = \"/nonexistent/ca.crt\"\n").find("mqtt.tls_ca: cannot read /nonexistent/ca.crt"),
            std::string::npos);
  const auto f = temp_file("mqtt-cert", "x");
  EXPECT_NE(error_of("[mqtt]\ntls_ca = \"" + f + "\"\ntls_cert = \"" + f + "\"\n").find("mqtt.tls_key: set tls_cert and tls_key together"),
            std::string::npos);
  EXPECT_NE(error_of("[mqtt]\ntls_cert = \"" + f + "\"\ntls_key = \"" + f + "\"\n").find("mqtt.tls_ca: is required with tls_cert"),
            std::string::npos);
  std::filesystem::remove(f);
  EXPECT_NE(error_of("[mqtt]\nbroker = \"x\"\n").find("test.toml:2: mqtt.broker: unknown key"), std::string::npos);
  EXPECT_NE(error_of("[mqtt]\nenabled = \"yes\"\n").find("mqtt.enabled: must be true or false"), std::string::npos);
}

TEST(MqttConfig, APasswordInClearToAnotherHostIsWarnedAbout) {
  const auto pw = temp_file("mqtt-pw2", "pw\n");
  const auto c = parse_config("[mqtt]\nenabled = true\nhost = \"10.0.0.5\"\nrig = \"r\"\nusername = \"u\"\npassword_file = \"" +
                              pw + "\"\n");
  const auto w = config_warnings(c);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("mqtt.password_file: the password goes to 10.0.0.5:1883 in clear text"), std::string::npos) << w[0];
  std::filesystem::remove(pw);
}

}  // namespace
}  // namespace graspd::daemon
