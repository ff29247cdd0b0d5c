// HidTransport through the HidBackend seam: selection by VID:PID/serial/path, reports as bytes, split reports,
// timeouts in ms, gone on unplug; the real hidapi backend where the machine allows.
#include "drivers/transport/hid.hpp"

#include <glob.h>

#include <gtest/gtest.h>

#include "drivers/transport/fake_hid.hpp"

namespace graspd::drivers::transport {
namespace {

HidDeviceInfo glove(std::string path, std::string serial) {
  HidDeviceInfo i;
  i.path = std::move(path);
  i.vendor_id = 0x1234;
  i.product_id = 0x5678;
  i.serial_number = std::move(serial);
  i.product = "CyberGlove HID";
  return i;
}

TEST(HidTransport, OpensTheDeviceWithTheRequestedSerial) {
  FakeHidBackend backend;
  auto a = backend.add_device(glove("/dev/hidraw0", "A1"));
  auto b = backend.add_device(glove("/dev/hidraw1", "B2"));
  HidSelector sel;
  sel.vendor_id = 0x1234;
  sel.product_id = 0x5678;
  sel.serial_number = "B2";
  auto t = HidTransport::open(backend, sel);
  ASSERT_TRUE(t) << t.error().message;
  EXPECT_EQ((*t)->name(), "hid:/dev/hidraw1");
  EXPECT_EQ((*t)->info().serial_number, "B2");
  EXPECT_EQ(a->open_count, 0);
  EXPECT_EQ(b->open_count, 1);
}

TEST(HidTransport, NoMatchingDeviceIsAClearError) {
  FakeHidBackend backend;
  backend.add_device(glove("/dev/hidraw0", "A1"));
  HidSelector sel;
  sel.vendor_id = 0x1234;
  sel.product_id = 0x5678;
  sel.serial_number = "ZZ";
  auto t = HidTransport::open(backend, sel);
  ASSERT_FALSE(t);
  EXPECT_NE(t.error().message.find("hid 1234:5678 serial ZZ: no such device (1 with these ids present)"),
            std::string::npos)
      << t.error().message;
  backend.fail_enumerate("udev unavailable");
  auto u = HidTransport::open(backend, sel);
  ASSERT_FALSE(u);
  EXPECT_NE(u.error().message.find("enumerate: udev unavailable"), std::string::npos);
}

TEST(HidTransport, OpensByPathAndFillsInfoFromEnumeration) {
  FakeHidBackend backend;
  backend.add_device(glove("/dev/hidraw3", "C3"));
  HidSelector sel;
  sel.path = "/dev/hidraw3";
  auto t = HidTransport::open(backend, sel);
  ASSERT_TRUE(t) << t.error().message;
  EXPECT_EQ((*t)->info().serial_number, "C3");
  sel.path = "/dev/hidraw9";
  auto missing = HidTransport::open(backend, sel);
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("hid:/dev/hidraw9: open"), std::string::npos);
}

TEST(HidTransport, ReadsReportsAsBytesSplittingLongOnes) {
  core::FakeClock clock(77);
  FakeHidBackend backend;
  auto dev = backend.add_device(glove("/dev/hidraw0", "A1"));
  dev->input_reports.push_back({0x01, 0x11, 0x13, 0x00, 0x05});
  dev->input_reports.push_back({0x02});
  auto t = HidTransport::open(backend, HidSelector{"/dev/hidraw0", 0, 0, std::nullopt}, clock);
  ASSERT_TRUE(t);
  std::uint8_t buf[3];
  auto r = (*t)->read_some(buf, 5 * core::kNsPerMs);
  ASSERT_EQ(r.status, IoStatus::ok);
  EXPECT_EQ(r.bytes, 3u);
  EXPECT_EQ(r.host_ns, 77);
  EXPECT_EQ(buf[2], 0x13);
  clock.advance(10);
  r = (*t)->read_some(buf, 5 * core::kNsPerMs);  // the rest of the same report, same arrival time
  ASSERT_EQ(r.bytes, 2u);
  EXPECT_EQ(r.host_ns, 77);
  EXPECT_EQ(buf[1], 0x05);
  r = (*t)->read_some(buf, 5 * core::kNsPerMs);
  ASSERT_EQ(r.bytes, 1u);
  EXPECT_EQ(buf[0], 0x02);
  EXPECT_EQ((*t)->read_some(buf, 1'500'000).status, IoStatus::timeout);
  EXPECT_EQ((*t)->read_some(buf, -1).status, IoStatus::timeout);  // the fake has nothing: returns at once
  EXPECT_EQ(dev->read_timeouts_ms, (std::vector<int>{5, 5, 2, -1}));  // ns rounded up to ms, −1 forever
}

TEST(HidTransport, UnplugIsGoneAndStaysGone) {
  FakeHidBackend backend;
  auto dev = backend.add_device(glove("/dev/hidraw0", "A1"));
  auto t = HidTransport::open(backend, HidSelector{"/dev/hidraw0", 0, 0, std::nullopt});
  ASSERT_TRUE(t);
  dev->unplugged = true;
  std::uint8_t buf[8];
  auto r = (*t)->read_some(buf, 0);
  EXPECT_EQ(r.status, IoStatus::gone);
  EXPECT_NE(r.message.find("hid:/dev/hidraw0: hid_read_timeout: No such device"), std::string::npos) << r.message;
  dev->unplugged = false;
  EXPECT_EQ((*t)->read_some(buf, 0).status, IoStatus::gone);
  const std::uint8_t w[] = {0, 1};
  EXPECT_EQ((*t)->write_all(w).status, IoStatus::gone);
}

TEST(HidTransport, WritesOneOutputReportAndDiscardsQueuedInput) {
  FakeHidBackend backend;
  auto dev = backend.add_device(glove("/dev/hidraw0", "A1"));
  dev->input_reports.push_back({1});
  dev->input_reports.push_back({2});
  auto t = HidTransport::open(backend, HidSelector{"/dev/hidraw0", 0, 0, std::nullopt});
  ASSERT_TRUE(t);
  const std::uint8_t report[] = {0x00, 'G'};
  auto r = (*t)->write_all(report);
  ASSERT_EQ(r.status, IoStatus::ok);
  EXPECT_EQ(r.bytes, 2u);
  ASSERT_EQ(dev->output_reports.size(), 1u);
  EXPECT_EQ(dev->output_reports[0], std::vector<std::uint8_t>({0x00, 'G'}));
  (*t)->discard_input();
  std::uint8_t buf[4];
  EXPECT_EQ((*t)->read_some(buf, 0).status, IoStatus::timeout);
}

bool have_hidraw() {
  glob_t g{};
  const bool any = ::glob("/dev/hidraw*", 0, nullptr, &g) == 0 && g.gl_pathc > 0;
  globfree(&g);
  return any;
}

TEST(HidapiBackend, EnumeratesRealDevices) {
  if (!have_hidraw()) GTEST_SKIP() << "no /dev/hidraw* on this machine: no HID device to enumerate";
  auto list = hidapi_backend().enumerate(0, 0);
  ASSERT_TRUE(list) << list.error().message;
  EXPECT_FALSE(list->empty());
  for (const auto& d : *list) EXPECT_FALSE(d.path.empty());
}

TEST(HidapiBackend, OpeningAMissingPathIsAnErrorValue) {
  auto t = HidTransport::open(hidapi_backend(), HidSelector{"/dev/hidraw-graspd-missing", 0, 0, std::nullopt});
  ASSERT_FALSE(t);
  EXPECT_NE(t.error().message.find("hid:/dev/hidraw-graspd-missing: open"), std::string::npos)
      << t.error().message;
}

}  // namespace
}  // namespace graspd::drivers::transport
