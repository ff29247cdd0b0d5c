// graspd.toml: the documented example loads, defaults hold, and every error names its key.
#include <gtest/gtest.h>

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

TEST(Config, DocumentedExampleLoadsWithTheDefaultsItShows) {
  const auto c = load_config(GRASPD_SOURCE_DIR "/daemon/graspd.toml.example");
  const Config defaults;
  EXPECT_EQ(c.server_name, defaults.server_name);
  EXPECT_EQ(c.max_clients, defaults.max_clients);
  EXPECT_EQ(c.delivery_threads, defaults.delivery_threads);
  EXPECT_EQ(c.max_message_bytes, 1u << 20);
  EXPECT_EQ(c.unix_listener.path, "/run/graspd/graspd.sock");
  EXPECT_EQ(c.unix_listener.mode, 0660u);
  EXPECT_EQ(c.unix_listener.group, "graspd");
  EXPECT_EQ(c.tcp_listener.address, "127.0.0.1");
  EXPECT_EQ(c.tcp_listener.port, 7390);
  EXPECT_EQ(c.queue.policy, QueuePolicy::queue_drop_oldest);
  EXPECT_EQ(c.queue.size, 64u);
  ASSERT_EQ(c.devices.size(), 2u);
  EXPECT_EQ(c.devices[0].name, "glove");
  EXPECT_EQ(c.devices[0].selector(), "/dev/graspd/cyberglove");
  EXPECT_EQ(c.devices[1].kind, "gypsy");
  EXPECT_EQ(c.devices[1].path, "/dev/graspd/exo");
}

TEST(Config, EmptyFileGivesDefaults) {
  const auto c = parse_config("");
  EXPECT_TRUE(c.devices.empty());
  EXPECT_TRUE(c.token.empty());
  EXPECT_TRUE(c.unix_listener.enabled);
}

TEST(Config, UsbDeviceNeedsASerialNumber) {
  const auto e = error_of("[[device]]\nname = \"glove\"\nkind = \"cyberglove\"\nusb = \"0403:6001\"\n");
  EXPECT_NE(e.find("device[0].serial"), std::string::npos) << e;
  const auto c = parse_config("[[device]]\nname = \"glove\"\nkind = \"cyberglove\"\nusb = \"0403:6001\"\nserial = \"FT1\"\n");
  ASSERT_EQ(c.devices.size(), 1u);
  EXPECT_EQ(*c.devices[0].usb_vid, 0x0403);
  EXPECT_EQ(*c.devices[0].usb_pid, 0x6001);
  EXPECT_EQ(c.devices[0].selector(), "usb 0403:6001 serial FT1");
}

TEST(Config, DeviceNeedsExactlyOneWayToFindIt) {
  EXPECT_NE(error_of("[[device]]\nname = \"g\"\nkind = \"cyberglove\"\n").find("device[0].path"), std::string::npos);
  EXPECT_NE(error_of("[[device]]\nname = \"g\"\nkind = \"cyberglove\"\npath = \"/dev/a\"\nudev_symlink = \"b\"\n")
                .find("exactly one"),
            std::string::npos);
}

TEST(Config, ErrorsNameTheKey) {
  EXPECT_NE(error_of("[server]\nmax_clients = 0\n").find("server.max_clients"), std::string::npos);
  EXPECT_NE(error_of("[server]\nmax_clients = \"many\"\n").find("server.max_clients: must be an integer"),
            std::string::npos);
  EXPECT_NE(error_of("[server]\nlog_level = \"loud\"\n").find("server.log_level"), std::string::npos);
  EXPECT_NE(error_of("[server]\ndelivery_threads = 65\n").find("server.delivery_threads"), std::string::npos);
  EXPECT_NE(error_of("[listen.unix]\nmode = \"0999\"\n").find("listen.unix.mode"), std::string::npos);
  EXPECT_NE(error_of("[listen.unix]\npath = \"relative.sock\"\n").find("listen.unix.path"), std::string::npos);
  EXPECT_NE(error_of("[listen.tcp]\nport = 70000\n").find("listen.tcp.port"), std::string::npos);
  EXPECT_NE(error_of("[queue]\nsize = 10\nmax_size = 5\n").find("queue.size"), std::string::npos);
  EXPECT_NE(error_of("[queue]\npolicy = \"fast\"\n").find("queue.policy"), std::string::npos);
  EXPECT_NE(error_of("[[device]]\nname = \"g\"\nkind = \"mouse\"\npath = \"/dev/a\"\n").find("device[0].kind"),
            std::string::npos);
  EXPECT_NE(error_of("[[device]]\nname = \"g\"\nkind = \"cyberglove\"\nusb = \"403:6001\"\nserial = \"x\"\n").find("device[0].usb"),
            std::string::npos);
}

TEST(Config, UnknownKeysAreRefusedWithTheirLine) {
  const auto e = error_of("[server]\nname = \"x\"\nmax_clinets = 3\n");
  EXPECT_NE(e.find("test.toml:3: server.max_clinets: unknown key"), std::string::npos) << e;
  EXPECT_NE(error_of("[listen.tcp]\nadress = \"127.0.0.1\"\n").find("listen.tcp.adress"), std::string::npos);
  EXPECT_NE(error_of("[extra]\n").find("extra: unknown key"), std::string::npos);
}

TEST(Config, NonLoopbackTcpIsRefusedUnlessAllowed) {
  const auto e = error_of("[listen.tcp]\naddress = \"0.0.0.0\"\n");
  EXPECT_NE(e.find("listen.tcp.address"), std::string::npos) << e;
  EXPECT_NE(e.find("allow_remote"), std::string::npos) << e;
  const auto c = parse_config("[listen.tcp]\naddress = \"0.0.0.0\"\nallow_remote = true\n");
  EXPECT_TRUE(c.tcp_listener.allow_remote);
  EXPECT_NO_THROW(parse_config("[listen.tcp]\naddress = \"::1\"\n"));
  EXPECT_NO_THROW(parse_config("[listen.tcp]\naddress = \"127.0.0.2\"\n"));
  EXPECT_NE(error_of("[listen.tcp]\naddress = \"localhost.example\"\n").find("not an IPv4 or IPv6"), std::string::npos);
}

TEST(Config, DuplicateDeviceNamesAreRefused) {
  const auto e = error_of("[[device]]\nname = \"g\"\nkind = \"cyberglove\"\npath = \"/a\"\n"
                          "[[device]]\nname = \"g\"\nkind = \"gypsy\"\npath = \"/b\"\n");
  EXPECT_NE(e.find("device[1].name"), std::string::npos) << e;
}

TEST(Config, TomlSyntaxErrorsGiveLineAndColumn) {
  const auto e = error_of("[server\n");
  EXPECT_EQ(e.rfind("test.toml:1:", 0), 0u) << e;
}

TEST(Config, TokenAndTokenFileAreExclusive) {
  EXPECT_NE(error_of("[server]\ntoken = \"a\"\ntoken_file = \"/x\"\n").find("server.token_file"), std::string::npos);
  EXPECT_NE(error_of("[server]\ntoken_file = \"/nonexistent/token\"\n").find("cannot read /nonexistent/token"),
            std::string::npos);
  EXPECT_EQ(parse_config("[server]\ntoken = \"s3cret\"\n").token, "s3cret");
}

TEST(Config, MissingFileNamesThePath) {
  try {
    load_config("/nonexistent/graspd.toml");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/graspd.toml"), std::string::npos);
  }
}

TEST(Config, ExoOverCanTakesInterfaceFiltersBaseIdAndChannels) {
  const auto c = parse_config(R"([[device]]
name = "exo"
kind = "gypsy"
transport = "can"
can_interface = "can1"
can_filters = ["0x300/0x7F0", "18FF0001"]
can_base_id = 0x310
can_channels = 12
)");
  ASSERT_EQ(c.devices.size(), 1u);
  const DeviceConfig& d = c.devices[0];
  EXPECT_EQ(d.transport, "can");
  EXPECT_EQ(d.can_interface, "can1");
  EXPECT_EQ(d.selector(), "can can1");
  ASSERT_EQ(d.can_filters.size(), 2u);
  EXPECT_EQ(d.can_filters[0].id, 0x300u);
  EXPECT_EQ(d.can_filters[0].mask, 0x7F0u);
  EXPECT_FALSE(d.can_filters[0].extended);
  EXPECT_EQ(d.can_filters[1].id, 0x18FF0001u);
  EXPECT_EQ(d.can_filters[1].mask, 0x1FFFFFFFu);
  EXPECT_TRUE(d.can_filters[1].extended);
  EXPECT_EQ(d.can_base_id, 0x310u);
  EXPECT_EQ(d.can_channels, 12u);
  // can_interface alone implies transport = "can" (the older form); a serial device stays serial.
  const auto implied = parse_config("[[device]]\nname = \"exo\"\nkind = \"gypsy\"\ncan_interface = \"can0\"\n");
  EXPECT_EQ(implied.devices[0].transport, "can");
  const auto serial = parse_config("[[device]]\nname = \"exo\"\nkind = \"gypsy\"\npath = \"/dev/ttyUSB1\"\n");
  EXPECT_EQ(serial.devices[0].transport, "serial");
}

TEST(Config, CanTransportErrorsNameTheKey) {
  const std::string head = "[[device]]\nname = \"exo\"\nkind = \"gypsy\"\n";
  EXPECT_NE(error_of(head + "transport = \"usb\"\npath = \"/dev/x\"\n").find("device[0].transport: 'usb' is not serial or can"),
            std::string::npos);
  EXPECT_NE(error_of(head + "transport = \"can\"\n").find("device[0].can_interface: is required"), std::string::npos);
  EXPECT_NE(error_of(head + "transport = \"serial\"\ncan_interface = \"can0\"\n").find("device[0].can_interface"),
            std::string::npos);
  EXPECT_NE(error_of(head + "can_interface = \"can0\"\ncan_filters = [\"0x3G0\"]\n").find("device[0].can_filters[0]"),
            std::string::npos);
  EXPECT_NE(error_of(head + "can_interface = \"can0\"\ncan_filters = \"0x300\"\n").find("device[0].can_filters"),
            std::string::npos);
  EXPECT_NE(error_of(head + "path = \"/dev/x\"\ncan_filters = [\"0x300\"]\n").find("device[0].can_filters: only applies"),
            std::string::npos);
  EXPECT_NE(error_of(head + "can_interface = \"can0\"\ncan_channels = 49\n").find("device[0].can_channels"),
            std::string::npos);
  EXPECT_NE(error_of("[[device]]\nname = \"g\"\nkind = \"cyberglove\"\ncan_interface = \"can0\"\n").find("only the gypsy"),
            std::string::npos);
}

TEST(Config, GloveRateIsANumberOfHzForTheCyberGloveOnly) {
  const std::string glove = "[[device]]\nname = \"g\"\nkind = \"cyberglove\"\npath = \"/dev/x\"\n";
  EXPECT_DOUBLE_EQ(parse_config(glove).devices[0].rate_hz, 100.0);
  EXPECT_DOUBLE_EQ(parse_config(glove + "rate_hz = 120\n").devices[0].rate_hz, 120.0);
  EXPECT_DOUBLE_EQ(parse_config(glove + "rate_hz = 90.5\n").devices[0].rate_hz, 90.5);
  EXPECT_NE(error_of(glove + "rate_hz = 121\n").find("device[0].rate_hz: must be"), std::string::npos);
  EXPECT_NE(error_of(glove + "rate_hz = \"fast\"\n").find("device[0].rate_hz"), std::string::npos);
  EXPECT_NE(error_of("[[device]]\nname = \"e\"\nkind = \"gypsy\"\npath = \"/dev/y\"\nrate_hz = 60\n").find("only the cyberglove"),
            std::string::npos);
}

TEST(Config, RecorderClipsDirWithItsOldNameAccepted) {
  EXPECT_EQ(parse_config("").clips_dir, "/var/lib/graspd/clips");
  EXPECT_EQ(parse_config("[recorder]\nclips_dir = \"/srv/clips\"\n").clips_dir, "/srv/clips");
  EXPECT_EQ(parse_config("[files]\nclips_dir = \"/srv/old\"\n").clips_dir, "/srv/old");
  EXPECT_NE(error_of("[recorder]\nclips_dir = \"rel\"\n").find("recorder.clips_dir: must be an absolute path"),
            std::string::npos);
  EXPECT_NE(error_of("[files]\nclips_dir = \"/a\"\n[recorder]\nclips_dir = \"/b\"\n").find("recorder.clips_dir: set"),
            std::string::npos);
  EXPECT_NE(error_of("[recorder]\nclip_dir = \"/b\"\n").find("recorder.clip_dir: unknown key"), std::string::npos);
}

TEST(Config, FilesClipsDirRefusesARelativePathLikeRecorderClipsDir) {
  EXPECT_NE(error_of("[files]\nclips_dir = \"rel/dir\"\n").find("files.clips_dir: must be an absolute path"),
            std::string::npos);
  EXPECT_NE(error_of("[files]\nclips_dir = \"\"\n").find("files.clips_dir: must be an absolute path"),
            std::string::npos);
}

// The warnings graspd logs at start and with --check-config, from a configuration that parses.
std::vector<std::string> warnings_of(const std::string& text) { return config_warnings(parse_config(text, "test.toml")); }

TEST(ConfigWarnings, DevicesWithoutASubjectAreNamedWithTheKeyToSet) {
  const auto w = warnings_of(
      "[[device]]\nname = \"glove\"\nkind = \"cyberglove\"\npath = \"/dev/ttyUSB0\"\n"
      "[[device]]\nname = \"exo\"\nkind = \"gypsy\"\nudev_symlink = \"graspd/exo\"\n");
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("files.subject is not set"), std::string::npos) << w[0];
  EXPECT_NE(w[0].find("'glove' (/dev/ttyUSB0)"), std::string::npos) << w[0];
  EXPECT_NE(w[0].find("'exo' (/dev/graspd/exo)"), std::string::npos) << w[0];
  EXPECT_NE(w[0].find("will not be opened"), std::string::npos) << w[0];
}

TEST(ConfigWarnings, ATreeWithoutASubjectIsNamed) {
  const auto w = warnings_of("[files]\ntree = \"/srv/tree.gmt\"\n");
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("files.tree (/srv/tree.gmt) will not be loaded"), std::string::npos) << w[0];
}

TEST(ConfigWarnings, ASubjectMakesDevicesAndTreeQuiet) {
  EXPECT_TRUE(warnings_of("[files]\nsubject = \"/etc/graspd/s.toml\"\ntree = \"/t.gmt\"\n[[device]]\nname = \"g\"\n"
                          "kind = \"cyberglove\"\npath = \"/dev/x\"\n")
                  .empty());
  EXPECT_TRUE(warnings_of("").empty());
}

TEST(ConfigWarnings, TheShippedExampleSaysItsDevicesWillNotBeOpened) {
  const auto w = config_warnings(load_config(GRASPD_SOURCE_DIR "/daemon/graspd.toml.example"));
  bool devices = false;
  for (const auto& line : w) devices |= line.find("'glove' (/dev/graspd/cyberglove), 'exo' (/dev/graspd/exo)") != std::string::npos;
  EXPECT_TRUE(devices) << (w.empty() ? "(no warning)" : w[0]);
}

TEST(ConfigWarnings, ASetGroupThatDoesNotExistIsNamedButTheMissingDefaultIsNot) {
  const auto w = warnings_of("[listen.unix]\ngroup = \"nosuchgroup-graspd-test\"\npath = \"/tmp/g.sock\"\n");
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("listen.unix.group: there is no group 'nosuchgroup-graspd-test'"), std::string::npos) << w[0];
  EXPECT_NE(w[0].find("/tmp/g.sock"), std::string::npos) << w[0];
  EXPECT_TRUE(warnings_of("[listen.unix]\ngroup = \"root\"\n").empty());  // exists on every Linux host
  EXPECT_TRUE(warnings_of("[listen.unix]\ngroup = \"\"\n").empty());
  EXPECT_TRUE(warnings_of("[listen.unix]\ngroup = \"graspd\"\n").empty());  // the default: quiet either way
  EXPECT_TRUE(warnings_of("[listen.unix]\nenabled = false\ngroup = \"nosuchgroup-graspd-test\"\n").empty());
}

}  // namespace
}  // namespace graspd::daemon
