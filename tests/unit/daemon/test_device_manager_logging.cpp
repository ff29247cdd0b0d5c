// What graspd logs about a device it cannot open: the first failure at warn with the device, its path and the
// reason (each said once), repeats of the same failure rarely (after 2, 4, 8 ... attempts), the recovery once, and
// every failed attempt counted in health.errors; the same for the glove and the exoskeleton (OpenFailureLog and
// DeviceManager). And an exoskeleton whose port stays open while its frames stop: the driver's silence log speaks,
// the device manager's state changes go to clients only.
#include <gtest/gtest.h>
#include <pty.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <atomic>
#include <functional>
#include <mutex>

#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include "capture/device_manager.hpp"
#include "capture/device_manager_log.hpp"
#include "drivers/gypsy/codec.hpp"

namespace graspd::capture {
namespace {

namespace fs = std::filesystem;
namespace v1 = graspd::v1;
constexpr core::Nanos kMs = core::kNsPerMs;

TEST(OpenFailureLog, TheFirstFailureIsLoggedWithItsReason) {
  OpenFailureLog log;
  const auto line = log.failed("open /dev/x: No such file or directory", 0);
  ASSERT_TRUE(line);
  EXPECT_EQ(*line, "open /dev/x: No such file or directory");
}

TEST(OpenFailureLog, RepeatsOfTheSameFailureAreLoggedAfterPowersOfTwoAttemptsWithTheCount) {
  OpenFailureLog log;
  std::vector<std::uint64_t> logged_at;
  std::vector<std::string> lines;
  for (std::uint64_t i = 1; i <= 100; ++i) {
    if (auto line = log.failed("gone", static_cast<core::Nanos>(i) * 250 * kMs)) {
      logged_at.push_back(i);
      lines.push_back(*line);
    }
  }
  EXPECT_EQ(logged_at, (std::vector<std::uint64_t>{1, 2, 4, 8, 16, 32, 64}));
  ASSERT_EQ(lines.size(), 7u);
  EXPECT_EQ(lines[3], "still failing: 8 failed attempts in 1.8 s: gone");
  EXPECT_EQ(log.failing_attempts(), 100u);
}

TEST(OpenFailureLog, ARepeatIsLoggedAtLeastOnceEveryMaxQuiet) {
  OpenFailureLog log(60 * core::kNsPerSec);
  int lines = 0;
  // 1000 attempts a second apart: powers of two give 10 lines; a line at least every minute adds the rest.
  for (int i = 0; i < 1000; ++i) lines += log.failed("gone", static_cast<core::Nanos>(i) * core::kNsPerSec) ? 1 : 0;
  EXPECT_GE(lines, 1000 / 60);
  EXPECT_LE(lines, 1000 / 60 + 11);
}

TEST(OpenFailureLog, AChangedReasonIsLoggedAtOnce) {
  OpenFailureLog log;
  EXPECT_TRUE(log.failed("absent", 0));
  EXPECT_TRUE(log.failed("absent", 1 * kMs));  // the 2nd in a row: a power of two
  EXPECT_FALSE(log.failed("absent", 2 * kMs));
  const auto line = log.failed("permission denied", 3 * kMs);
  ASSERT_TRUE(line);
  EXPECT_NE(line->find("permission denied"), std::string::npos) << *line;
  EXPECT_NE(line->find("4 failed attempts"), std::string::npos) << *line;
}

TEST(OpenFailureLog, TheRecoveryIsLoggedOnceWithTheFailedAttempts) {
  OpenFailureLog log;
  EXPECT_FALSE(log.recovered(0));  // nothing failed: nothing to say
  for (int i = 0; i < 5; ++i) (void)log.failed("absent", i * 100 * kMs);
  const auto line = log.recovered(1000 * kMs);
  ASSERT_TRUE(line);
  EXPECT_EQ(*line, "open again after 5 failed attempts in 1.0 s (last: absent)");
  EXPECT_FALSE(log.recovered(1100 * kMs));
  EXPECT_EQ(log.failing_attempts(), 0u);
  EXPECT_TRUE(log.failed("absent", 2000 * kMs));  // a new outage starts with a line again
}

TEST(DeviceTexts, AStatusReasonIsTheTransportsOrTheLookupsOwnWords) {
  EXPECT_EQ(status_reason("cyberglove /dev/x: open: No such file or directory", "cyberglove", "glove"),
            "/dev/x: open: No such file or directory");
  EXPECT_EQ(status_reason("gypsy exo: gone: /dev/x: read: end of file", "gypsy", "exo"),
            "gone: /dev/x: read: end of file");
  EXPECT_EQ(status_reason("cyberglove device glove: udev symlink /dev/g is absent", "cyberglove", "glove"),
            "udev symlink /dev/g is absent");
  EXPECT_EQ(status_reason("/dev/x: open: Permission denied", "cyberglove", "glove"), "/dev/x: open: Permission denied");
}

TEST(DeviceTexts, ALogLineThatNamesThePathDropsItFromTheMessageOnly) {
  EXPECT_EQ(without_path("/dev/x: open: No such file or directory", "/dev/x"), "open: No such file or directory");
  EXPECT_EQ(without_path("/dev/ttyUSB0: open: Permission denied", "usb 0403:6001 serial A1"),
            "/dev/ttyUSB0: open: Permission denied") << "a resolved path that is not the one shown stays";
  EXPECT_EQ(without_path("/dev/x1: open: No such file", "/dev/x"), "/dev/x1: open: No such file");
  EXPECT_EQ(without_path("handshake ok on /dev/x", "/dev/x"), "handshake ok on /dev/x");
}

// Captures graspd's log (the default spdlog logger) for one test.
class DeviceLogging : public ::testing::Test {
 protected:
  void SetUp() override {
    previous_ = spdlog::default_logger();
    auto sink = std::make_shared<spdlog::sinks::ostream_sink_mt>(log_);
    auto logger = std::make_shared<spdlog::logger>("test", sink);
    logger->set_pattern("%l: %v");
    logger->set_level(spdlog::level::info);
    spdlog::set_default_logger(logger);
    dir_ = fs::temp_directory_path() / ("graspd-devlog-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    spdlog::set_default_logger(previous_);
    fs::remove_all(dir_);
  }
  // The log lines that contain `needle` (after the device manager stopped).
  std::vector<std::string> lines_with(const std::string& needle) {
    std::vector<std::string> out;
    std::istringstream in(log_.str());
    for (std::string line; std::getline(in, line);) {
      if (line.find(needle) != std::string::npos) out.push_back(line);
    }
    return out;
  }
  static DeviceConfig device(const std::string& name, const std::string& kind, const std::string& path) {
    DeviceConfig d;
    d.name = name;
    d.kind = kind;
    d.path = path;
    return d;
  }
  static DeviceManagerOptions fast() {
    DeviceManagerOptions o;
    o.retry_ns = 2 * kMs;
    return o;
  }
  // Polls until every device counted at least `errors` errors, or 5 s pass.
  static void wait_for_errors(const DeviceManager& m, std::uint64_t errors) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (std::chrono::steady_clock::now() < deadline) {
      bool all = true;
      for (const auto& s : m.statuses()) all &= s.health().errors() >= errors;
      if (all) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  // The most lines a run of `attempts` identical failures may log: 1, 2, 4, 8 ... up to attempts.
  static std::size_t most_lines(std::uint64_t attempts) {
    return static_cast<std::size_t>(std::floor(std::log2(static_cast<double>(attempts)))) + 1;
  }

  std::shared_ptr<spdlog::logger> previous_;
  std::ostringstream log_;
  fs::path dir_;
};

TEST_F(DeviceLogging, AMissingGloveAndExoAreLoggedAtWarnRarelyAndCounted) {
  const std::string glove = (dir_ / "no-glove").string(), exo = (dir_ / "no-exo").string();
  DeviceManager m({device("glove", "cyberglove", glove), device("exo", "gypsy", exo)}, {}, fast());
  ASSERT_TRUE(m.start());
  wait_for_errors(m, 40);
  m.stop();
  for (const auto& s : m.statuses()) {
    SCOPED_TRACE(s.device());
    ASSERT_GE(s.health().errors(), 40u) << "every failed attempt counts";
    const std::string path = s.device() == "glove" ? glove : exo;
    const auto warns = lines_with("warning: device " + s.device() + " (" + path + ")");
    ASSERT_GE(warns.size(), 1u) << log_.str();
    EXPECT_LE(warns.size(), most_lines(s.health().errors())) << log_.str();
    EXPECT_EQ(warns[0], "warning: device " + s.device() + " (" + path +
                            "): open: No such file or directory; retrying every 2 ms");
    EXPECT_NE(warns.back().find("still failing"), std::string::npos) << warns.back();
    EXPECT_EQ(s.state(), v1::DEVICE_STATE_OFFLINE);
    EXPECT_EQ(s.message(), path + ": open: No such file or directory") << "the transport's words, once";
  }
  EXPECT_TRUE(lines_with("next attempt in").empty()) << "the exoskeleton's driver logged each attempt:\n" << log_.str();
}

TEST_F(DeviceLogging, AGlovePathThatIsNotATtyIsLoggedWithTheReason) {
  const std::string file = (dir_ / "notatty.txt").string();
  std::ofstream(file) << "not a serial port\n";
  DeviceManager m({device("glove", "cyberglove", file)}, {}, fast());
  ASSERT_TRUE(m.start());
  wait_for_errors(m, 10);
  m.stop();
  const auto warns = lines_with("warning: device glove (" + file + "): ");
  ASSERT_GE(warns.size(), 1u) << log_.str();
  EXPECT_NE(warns[0].find("): tcgetattr"), std::string::npos) << "the step, after the path: " << warns[0];
  EXPECT_EQ(warns[0].find(file), warns[0].rfind(file)) << "the path once: " << warns[0];
  EXPECT_GE(m.statuses()[0].health().errors(), 10u);
}

TEST_F(DeviceLogging, TheExoskeletonComingBackIsLoggedOnceWithTheFailedAttempts) {
  const fs::path link = dir_ / "exo";
  DeviceManager m({device("exo", "gypsy", link.string())}, {}, fast());
  ASSERT_TRUE(m.start());
  wait_for_errors(m, 5);
  int master = -1, slave = -1;
  char name[128] = {};
  ASSERT_EQ(::openpty(&master, &slave, name, nullptr, nullptr), 0);
  fs::create_symlink(name, link);  // the adapter is plugged in
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (lines_with("open again after").empty() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  m.stop();
  ::close(slave);
  ::close(master);
  const auto back = lines_with("open again after");
  ASSERT_EQ(back.size(), 1u) << log_.str();
  EXPECT_NE(back[0].find("info: device exo (" + link.string() + "): open again after "), std::string::npos) << back[0];
  EXPECT_NE(back[0].find("No such file or directory"), std::string::npos) << back[0];
}

// The exoskeleton's statuses as clients get them, and a wait on them.
struct StatusLog {
  std::mutex mutex;
  std::vector<v1::DeviceStatus> statuses;
  void add(const v1::DeviceStatus& s) {
    std::lock_guard lock(mutex);
    statuses.push_back(s);
  }
  // Polls until some status from index `from` on matches, or 6 s pass; returns the index after it (0 = none).
  std::size_t wait_for(std::size_t from, const std::function<bool(const v1::DeviceStatus&)>& match) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(6);
    while (std::chrono::steady_clock::now() < deadline) {
      {
        std::lock_guard lock(mutex);
        for (std::size_t i = from; i < statuses.size(); ++i) {
          if (match(statuses[i])) return i + 1;
        }
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return 0;
  }
};

TEST_F(DeviceLogging, AnExoskeletonGoingSilentIsLoggedByItsDriverAloneWhileClientsGetEveryState) {
  int master = -1, slave = -1;
  char name[128] = {};
  ASSERT_EQ(::openpty(&master, &slave, name, nullptr, nullptr), 0);
  const fs::path link = dir_ / "exo";
  fs::create_symlink(name, link);
  std::atomic<bool> streaming{true}, done{false};
  std::thread suit([&] {  // 120 Hz frames while streaming; the port stays open while it is not (suit off)
    for (std::uint16_t counter = 0; !done; ++counter) {
      if (streaming) {
        drivers::gypsy::Frame f;
        f.counter = counter;
        f.channel_count = 7;
        const auto bytes = drivers::gypsy::encode_serial(f);
        (void)!::write(master, bytes.data(), bytes.size());
      }
      std::this_thread::sleep_for(std::chrono::microseconds(8333));
    }
  });
  StatusLog seen;
  DeviceCallbacks cb;
  cb.on_status = [&](const v1::DeviceStatus& s) { seen.add(s); };
  DeviceManager m({device("exo", "gypsy", link.string())}, cb, fast());
  ASSERT_TRUE(m.start());
  const auto state_is = [](v1::DeviceState state) {
    return [state](const v1::DeviceStatus& s) { return s.state() == state; };
  };
  const std::size_t connected = seen.wait_for(0, state_is(v1::DEVICE_STATE_CONNECTED));
  streaming = false;  // silent: 250 ms later the first silence, after 2 s a reopen, 250 ms later the next silence
  const std::size_t reopened = connected ? seen.wait_for(connected, [](const v1::DeviceStatus& s) {
    return s.state() == v1::DEVICE_STATE_RECONNECTING && s.message().starts_with("reopened");
  }) : 0;
  streaming = true;
  const std::size_t back = reopened ? seen.wait_for(reopened, state_is(v1::DEVICE_STATE_CONNECTED)) : 0;
  m.stop();
  done = true;
  suit.join();
  ::close(slave);
  ::close(master);
  ASSERT_NE(connected, 0u) << log_.str();
  ASSERT_NE(reopened, 0u) << "no reopen after 2 s of silence:\n" << log_.str();
  ASSERT_NE(back, 0u) << "frames did not come back:\n" << log_.str();
  EXPECT_NE(seen.wait_for(connected, state_is(v1::DEVICE_STATE_LOST)), 0u) << "clients are told it is lost";
  const auto states = lines_with("DEVICE_STATE_");
  ASSERT_EQ(states.size(), 1u) << "only the first connect is a state line:\n" << log_.str();
  EXPECT_NE(states[0].find("info: device exo (" + link.string() + "): DEVICE_STATE_CONNECTED"), std::string::npos);
  const auto first = lines_with("no frames for");
  ASSERT_EQ(first.size(), 1u) << log_.str();
  EXPECT_EQ(first[0].rfind("warning: gypsy exo (" + link.string() + "): no frames for 0.", 0), 0u) << first[0];
  EXPECT_LE(lines_with("still no frames").size(), 1u) << "the 2nd silence at most:\n" << log_.str();
  const auto again = lines_with("frames again after");
  ASSERT_EQ(again.size(), 1u) << log_.str();
  EXPECT_EQ(again[0].rfind("info: gypsy exo (" + link.string() + "): frames again after ", 0), 0u) << again[0];
  EXPECT_NE(again[0].find(" s of silence ("), std::string::npos) << again[0];
  EXPECT_TRUE(lines_with("reconnected").empty()) << log_.str();
}

}  // namespace
}  // namespace graspd::capture
