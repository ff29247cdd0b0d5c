// SocketCAN: on a kernel without CAN the transport returns an error value naming the interface; with CAN
// (a vcan0 interface) frames go out and come back. The fake-side twin is candump_test (CandumpReplay).
#include "drivers/transport/can.hpp"

#include <sys/socket.h>
#include <unistd.h>
#include <linux/can.h>

#include <gtest/gtest.h>

#include <cerrno>

namespace graspd::drivers::transport {
namespace {

bool kernel_has_can() {
  const int fd = ::socket(AF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0) return false;
  ::close(fd);
  return true;
}

TEST(SocketCan, MissingKernelSupportIsAnErrorValueNamingTheInterface) {
  if (kernel_has_can()) GTEST_SKIP() << "this kernel has SocketCAN; the no-CAN path cannot be exercised here";
  auto t = SocketCanTransport::open("can0", {CanFilter{0x300, 0x7F0, false}});
  ASSERT_FALSE(t);
  EXPECT_EQ(t.error().code, EAFNOSUPPORT);
  EXPECT_NE(t.error().message.find("can0: socket(AF_CAN, SOCK_RAW, CAN_RAW): SocketCAN not available in this kernel"),
            std::string::npos)
      << t.error().message;
}

TEST(SocketCan, RejectsAnInvalidInterfaceNameBeforeAnySyscall) {
  auto t = SocketCanTransport::open(std::string(40, 'x'));
  ASSERT_FALSE(t);
  EXPECT_NE(t.error().message.find("not a valid CAN interface name"), std::string::npos);
}

TEST(SocketCan, UnknownInterfaceIsNamed) {
  if (!kernel_has_can()) GTEST_SKIP() << "SocketCAN not available in this kernel (no CONFIG_CAN)";
  auto t = SocketCanTransport::open("nocan42");
  ASSERT_FALSE(t);
  EXPECT_NE(t.error().message.find("nocan42: if_nametoindex"), std::string::npos) << t.error().message;
}

TEST(SocketCan, FramesRoundTripOnVcan0) {
  if (!kernel_has_can()) GTEST_SKIP() << "SocketCAN not available in this kernel (no CONFIG_CAN)";
  auto rx = SocketCanTransport::open("vcan0", {CanFilter{0x300, 0x7F0, false}});
  if (!rx) GTEST_SKIP() << "no vcan0 interface: " << rx.error().message;
  auto tx = SocketCanTransport::open("vcan0");
  ASSERT_TRUE(tx) << tx.error().message;
  CanFrame other;
  other.id = 0x123;  // filtered out
  ASSERT_EQ((*tx)->write_frame(other).status, IoStatus::ok);
  CanFrame f;
  f.id = 0x301;
  f.dlc = 8;
  f.data = {0x0A, 0x0B, 0x0C, 0x0D, 0x0E, 0x0F, 0x10, 0x11};
  ASSERT_EQ((*tx)->write_frame(f).status, IoStatus::ok);
  CanFrame got;
  const IoResult r = (*rx)->read_frame(got, core::kNsPerSec);
  ASSERT_EQ(r.status, IoStatus::ok) << r.message;
  EXPECT_EQ(got.id, 0x301u);
  EXPECT_EQ(got.data, f.data);
  EXPECT_EQ((*rx)->read_frame(got, 20 * core::kNsPerMs).status, IoStatus::timeout);
}

}  // namespace
}  // namespace graspd::drivers::transport
