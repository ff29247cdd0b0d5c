// SerialPort on a pty pair: 8-bit clean both ways, bounded timeouts, gone when the master closes, clear errors.
#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <fstream>
#include <thread>

#include "drivers/transport/pty.hpp"
#include "drivers/transport/serial.hpp"
#include "io_helpers.hpp"

namespace graspd::drivers::transport {
namespace {

using testing::read_exactly;

std::vector<std::uint8_t> every_byte_value() {
  std::vector<std::uint8_t> v;
  for (int i = 0; i < 256; ++i) v.push_back(static_cast<std::uint8_t>(i));
  // The bytes a line discipline or XON/XOFF would eat or change, again, back to back.
  for (std::uint8_t b : {0x00, 0x11, 0x13, 0x03, 0x04, 0x0a, 0x0d, 0x7f, 0x1a, 0x08, 0x15}) v.push_back(b);
  return v;
}

struct PtyAndPort {
  std::unique_ptr<PtyPair> pty;
  std::unique_ptr<SerialPort> port;
};

PtyAndPort open_pair(const core::Clock& clock = core::MonotonicClock::instance()) {
  auto pty = PtyPair::open();
  EXPECT_TRUE(pty) << pty.error().message;
  auto port = SerialPort::open((*pty)->slave_path(), SerialConfig{}, clock);
  EXPECT_TRUE(port) << port.error().message;
  return {std::move(pty.value()), std::move(port.value())};
}

TEST(SerialPty, EmulatorToDriverBytesPassUnchanged) {
  auto [pty, port] = open_pair();
  const auto bytes = every_byte_value();
  ASSERT_EQ(pty->write_all(bytes).status, IoStatus::ok);
  EXPECT_EQ(read_exactly(*port, bytes.size()), bytes);
}

TEST(SerialPty, DriverToEmulatorBytesPassUnchanged) {
  auto [pty, port] = open_pair();
  const auto bytes = every_byte_value();
  ASSERT_EQ(port->write_all(bytes).status, IoStatus::ok);
  EXPECT_EQ(read_exactly(*pty, bytes.size()), bytes);
}

TEST(SerialPty, ReadTimesOutWithinItsBound) {
  auto [pty, port] = open_pair();
  std::uint8_t buf[8];
  const core::Nanos t0 = core::monotonic_now_ns();
  const IoResult r = port->read_some(buf, 50 * core::kNsPerMs);
  const core::Nanos took = core::monotonic_now_ns() - t0;
  EXPECT_EQ(r.status, IoStatus::timeout);
  EXPECT_GE(took, 45 * core::kNsPerMs);
  EXPECT_LT(took, 1000 * core::kNsPerMs);
  EXPECT_EQ(port->read_some(buf, 0).status, IoStatus::timeout);  // zero timeout: no wait
}

void ignore_signal(int) {}

TEST(SerialPty, SignalsDuringAWaitDoNotCutTheTimeoutShort) {
  struct sigaction sa {};
  sa.sa_handler = ignore_signal;  // no SA_RESTART: poll() fails with EINTR
  struct sigaction old {};
  ASSERT_EQ(::sigaction(SIGUSR1, &sa, &old), 0);
  auto [pty, port] = open_pair();
  const pthread_t reader = ::pthread_self();
  std::thread kicker([reader] {
    for (int i = 0; i < 5; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(15));
      ::pthread_kill(reader, SIGUSR1);
    }
  });
  std::uint8_t buf[4];
  const core::Nanos t0 = core::monotonic_now_ns();
  const IoResult r = port->read_some(buf, 150 * core::kNsPerMs);
  const core::Nanos took = core::monotonic_now_ns() - t0;
  kicker.join();
  ::sigaction(SIGUSR1, &old, nullptr);
  EXPECT_EQ(r.status, IoStatus::timeout) << r.message;
  EXPECT_GE(took, 145 * core::kNsPerMs);
  EXPECT_LT(took, 1000 * core::kNsPerMs);
}

TEST(SerialPty, StampsArrivalWithTheInjectedClock) {
  core::FakeClock clock(123'456'789);
  auto [pty, port] = open_pair(clock);
  const std::uint8_t b[] = {0x42};
  ASSERT_EQ(pty->write_all(b).status, IoStatus::ok);
  std::uint8_t buf[4];
  const IoResult r = port->read_some(buf, core::kNsPerSec);
  ASSERT_EQ(r.status, IoStatus::ok);
  EXPECT_EQ(r.host_ns, 123'456'789);
}

TEST(SerialPty, ClosingTheMasterMakesTheDriverSeeGone) {
  auto [pty, port] = open_pair();
  const std::uint8_t b[] = {0x01, 0x02};
  ASSERT_EQ(pty->write_all(b).status, IoStatus::ok);
  EXPECT_EQ(read_exactly(*port, 2).size(), 2u);
  pty->close();
  std::uint8_t buf[4];
  const core::Nanos t0 = core::monotonic_now_ns();
  const IoResult r = port->read_some(buf, core::kNsPerSec);
  EXPECT_EQ(r.status, IoStatus::gone) << r.message;
  EXPECT_LT(core::monotonic_now_ns() - t0, 500 * core::kNsPerMs);
  EXPECT_NE(r.message.find(pty->slave_path()), std::string::npos) << r.message;
  EXPECT_EQ(port->write_all(b).status, IoStatus::gone);
}

TEST(SerialPty, CloseWhenDrainedLetsTheDriverReadTheLastBytesFirst) {
  auto [pty, port] = open_pair();
  const std::vector<std::uint8_t> tail = {0x47, 0x11, 0x13, 0x00};
  ASSERT_EQ(pty->write_all(tail).status, IoStatus::ok);
  std::thread closer([&pty] { pty->close_when_drained(2 * core::kNsPerSec); });
  IoStatus last = IoStatus::ok;
  EXPECT_EQ(read_exactly(*port, tail.size(), 2 * core::kNsPerSec, &last), tail);
  read_exactly(*port, 1, 2 * core::kNsPerSec, &last);
  closer.join();
  EXPECT_EQ(last, IoStatus::gone);
}

TEST(SerialPty, WaitDrainedIsBoundedWhenNobodyReads) {
  auto [pty, port] = open_pair();
  const std::uint8_t b[] = {1, 2, 3};
  ASSERT_EQ(pty->write_all(b).status, IoStatus::ok);
  const core::Nanos t0 = core::monotonic_now_ns();
  EXPECT_FALSE(pty->wait_drained(50 * core::kNsPerMs));
  EXPECT_LT(core::monotonic_now_ns() - t0, core::kNsPerSec);
  EXPECT_EQ(read_exactly(*port, 3).size(), 3u);
  EXPECT_TRUE(pty->wait_drained(core::kNsPerSec));
}

TEST(SerialPty, MasterCloseWhileTheDriverWaitsWakesItWithGone) {
  auto [pty, port] = open_pair();
  std::thread closer([&pty] {
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
    pty->close();
  });
  std::uint8_t buf[4];
  const IoResult r = port->read_some(buf, 5 * core::kNsPerSec);
  closer.join();
  EXPECT_EQ(r.status, IoStatus::gone) << r.message;
}

TEST(SerialPty, HeldSlaveSurvivesADriverReopen) {
  auto pty = PtyPair::open();
  ASSERT_TRUE(pty);
  {
    auto first = SerialPort::open((*pty)->slave_path(), SerialConfig{});
    ASSERT_TRUE(first);
  }
  // The driver closed; the master just times out (slave held) and a second open still gets raw bytes.
  std::uint8_t buf[4];
  EXPECT_EQ((*pty)->read_some(buf, 10 * core::kNsPerMs).status, IoStatus::timeout);
  auto second = SerialPort::open((*pty)->slave_path(), SerialConfig{});
  ASSERT_TRUE(second);
  const std::uint8_t b[] = {0x13, 0x11, 0x0d};
  ASSERT_EQ((*second)->write_all(b).status, IoStatus::ok);
  EXPECT_EQ(read_exactly(**pty, 3), std::vector<std::uint8_t>({0x13, 0x11, 0x0d}));
}

TEST(SerialPty, ReleasedSlaveLetsTheMasterSeeTheDriverClose) {
  auto pty = PtyPair::open();
  ASSERT_TRUE(pty);
  auto port = SerialPort::open((*pty)->slave_path(), SerialConfig{});
  ASSERT_TRUE(port);
  (*pty)->release_slave();
  port.value().reset();
  std::uint8_t buf[4];
  EXPECT_EQ((*pty)->read_some(buf, core::kNsPerSec).status, IoStatus::gone);
}

TEST(SerialPty, WriteToAStalledLineIsBounded) {
  auto [pty, port] = open_pair();
  pty->set_write_timeout_ns(100 * core::kNsPerMs);
  const std::vector<std::uint8_t> big(1 << 20, 0x55);  // far more than the kernel buffers
  const core::Nanos t0 = core::monotonic_now_ns();
  const IoResult r = pty->write_all(big);
  EXPECT_EQ(r.status, IoStatus::error);
  EXPECT_EQ(r.error, ETIMEDOUT);
  EXPECT_LT(r.bytes, big.size());
  EXPECT_LT(core::monotonic_now_ns() - t0, 2 * core::kNsPerSec);
}

TEST(SerialPty, DiscardInputDropsWhatArrived) {
  auto [pty, port] = open_pair();
  const std::uint8_t junk[] = {1, 2, 3, 4};
  ASSERT_EQ(pty->write_all(junk).status, IoStatus::ok);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));  // let the pty deliver to the slave queue
  port->discard_input();
  const std::uint8_t fresh[] = {9};
  ASSERT_EQ(pty->write_all(fresh).status, IoStatus::ok);
  EXPECT_EQ(read_exactly(*port, 1), std::vector<std::uint8_t>({9}));
}

TEST(SerialPty, ReconfigureChangesTheLineSettings) {
  auto [pty, port] = open_pair();
  auto cfg = SerialConfig::parse("9600 7E2");
  ASSERT_TRUE(cfg);
  ASSERT_TRUE(port->reconfigure(*cfg));
  EXPECT_EQ(port->config().to_string(), "9600 7E2");
  SerialConfig bad;
  bad.baud = 12345;
  auto st = port->reconfigure(bad);
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("baud 12345"), std::string::npos);
  EXPECT_EQ(port->config().to_string(), "9600 7E2");
}

TEST(SerialPty, BytesQueuedBeforeTheDriverOpensAreDelivered) {
  auto pty = PtyPair::open();
  ASSERT_TRUE(pty);
  const std::vector<std::uint8_t> early = {0x47, 0x00, 0x13};  // a glove left streaming
  ASSERT_EQ((*pty)->write_all(early).status, IoStatus::ok);
  auto port = SerialPort::open((*pty)->slave_path(), SerialConfig{});
  ASSERT_TRUE(port);
  EXPECT_EQ(read_exactly(**port, 3), early);
}

TEST(SerialPty, EmptyBufferIsAnErrorNotGone) {
  auto [pty, port] = open_pair();
  const IoResult r = port->read_some({}, 0);
  EXPECT_EQ(r.status, IoStatus::error);
  EXPECT_EQ(pty->read_some({}, 0).status, IoStatus::error);
}

TEST(SerialPty, ExclusiveWhileOpenReleasedOnClose) {
  auto pty = PtyPair::open();
  ASSERT_TRUE(pty);
  const int probe = ::open((*pty)->slave_path().c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  ASSERT_GE(probe, 0);
  int excl = -1;
  {
    auto port = SerialPort::open((*pty)->slave_path(), SerialConfig{});
    ASSERT_TRUE(port);
    ASSERT_EQ(::ioctl(probe, TIOCGEXCL, &excl), 0);
    EXPECT_EQ(excl, 1);
  }
  ASSERT_EQ(::ioctl(probe, TIOCGEXCL, &excl), 0);
  EXPECT_EQ(excl, 0);  // a non-root driver can open it again
  ::close(probe);
}

TEST(SerialPort, NonStandardBaudIsAClearError) {
  SerialConfig c;
  c.baud = 250000;
  auto port = SerialPort::open("/dev/ttyS99", c);
  ASSERT_FALSE(port);
  EXPECT_NE(port.error().message.find("/dev/ttyS99: baud 250000 is not a standard rate"), std::string::npos)
      << port.error().message;
}

TEST(SerialPort, MissingPortNamesPathAndSyscall) {
  auto port = SerialPort::open("/dev/does-not-exist-graspd", SerialConfig{});
  ASSERT_FALSE(port);
  EXPECT_NE(port.error().message.find("/dev/does-not-exist-graspd: open:"), std::string::npos)
      << port.error().message;
  EXPECT_EQ(port.error().code, ENOENT);
}

TEST(SerialPort, ARegularFileIsNotASerialPort) {
  const std::string path = ::testing::TempDir() + "/not_a_tty";
  std::ofstream(path) << "x";
  auto port = SerialPort::open(path, SerialConfig{});
  ASSERT_FALSE(port);
  EXPECT_NE(port.error().message.find("tcgetattr"), std::string::npos) << port.error().message;
}

}  // namespace
}  // namespace graspd::drivers::transport
