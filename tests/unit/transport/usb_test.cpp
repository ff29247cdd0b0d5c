// USB matching, enumeration and hotplug through the UsbBackend seam (fake, native and rescan modes), and the
// real libusb backend on whatever this machine has (zero devices is fine).
#include "drivers/transport/usb.hpp"

#include <gtest/gtest.h>

#include <cstdlib>

#include "drivers/transport/fake_usb.hpp"

namespace graspd::drivers::transport {
namespace {

UsbDeviceInfo dev(std::uint8_t address, std::uint16_t vid, std::uint16_t pid, std::string serial) {
  UsbDeviceInfo d;
  d.bus = 1;
  d.address = address;
  d.port_path = "1-" + std::to_string(address);
  d.vendor_id = vid;
  d.product_id = pid;
  d.serial_number = std::move(serial);
  d.product = "Glove";
  return d;
}

struct Event {
  UsbEvent event;
  std::string key;
  std::string serial;
  friend bool operator==(const Event&, const Event&) = default;
};

struct Recorder {
  std::vector<Event> events;
  UsbEventFn fn() {
    return [this](UsbEvent e, const UsbDeviceInfo& d) { events.push_back({e, d.key(), d.serial_number}); };
  }
};

TEST(UsbMatch, ParsesIdsAndSerial) {
  auto m = UsbMatch::parse("046d:C52B/ABC-1");
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_EQ(m->vendor_id, 0x046d);
  EXPECT_EQ(m->product_id, 0xc52b);
  EXPECT_EQ(m->serial_number, "ABC-1");
  auto any = UsbMatch::parse("1234:*");
  ASSERT_TRUE(any);
  EXPECT_FALSE(any->product_id.has_value());
  EXPECT_FALSE(any->serial_number.has_value());
  EXPECT_TRUE(any->matches(dev(1, 0x1234, 0x9999, "x")));
  EXPECT_FALSE(any->matches(dev(1, 0x1235, 0x9999, "x")));
  EXPECT_FALSE(m->matches(dev(1, 0x046d, 0xc52b, "ABC-2")));
  EXPECT_TRUE(m->matches(dev(1, 0x046d, 0xc52b, "ABC-1")));
}

TEST(UsbMatch, RejectsNamingTheToken) {
  EXPECT_NE(UsbMatch::parse("046d").error().message.find("want VVVV:PPPP"), std::string::npos);
  EXPECT_NE(UsbMatch::parse("046dx:1").error().message.find("vendor id '046dx'"), std::string::npos);
  EXPECT_NE(UsbMatch::parse("046d:zz").error().message.find("product id 'zz'"), std::string::npos);
  EXPECT_NE(UsbMatch::parse("046d:1/").error().message.find("empty serial"), std::string::npos);
}

TEST(UsbDeviceInfo, DescribesItself) {
  auto d = dev(7, 0x046d, 0xc52b, "S9");
  d.manufacturer = "Acme";
  EXPECT_EQ(d.key(), "1:7");
  EXPECT_EQ(d.describe(), "1-7 046d:c52b serial S9 (Acme Glove)");
}

TEST(UsbEnumerator, FindsBySerialAndExplainsNoneOrMany) {
  FakeUsbBackend backend;
  backend.plug(dev(2, 0x1234, 0x5678, "A"));
  backend.plug(dev(3, 0x1234, 0x5678, "B"));
  backend.plug(dev(4, 0x1111, 0x2222, "C"));
  UsbEnumerator e(backend);
  auto b = e.find_one(UsbMatch::parse("1234:5678/B").value());
  ASSERT_TRUE(b) << b.error().message;
  EXPECT_EQ(b->address, 3);
  auto many = e.find_one(UsbMatch::parse("1234:5678").value());
  ASSERT_FALSE(many);
  EXPECT_NE(many.error().message.find("2 devices match (give a serial number)"), std::string::npos);
  EXPECT_NE(many.error().message.find("serial A"), std::string::npos);
  auto none = e.find_one(UsbMatch::parse("1234:5678/Z").value());
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message.find("no device 1234:5678/Z"), std::string::npos);
  EXPECT_EQ(e.find(UsbMatch{}).value().size(), 3u);
  backend.fail_list("bus gone");
  EXPECT_NE(e.find_one(UsbMatch{}).error().message.find("bus gone"), std::string::npos);
}

TEST(UsbHotplug, NativeEventsForMatchingDevicesOnly) {
  FakeUsbBackend backend(/*hotplug=*/true);
  backend.plug(dev(2, 0x1234, 0x5678, "A"));
  Recorder rec;
  UsbHotplug hp(backend, UsbMatch::parse("1234:5678").value(), rec.fn());
  ASSERT_TRUE(hp.start(/*report_present=*/true));
  EXPECT_TRUE(hp.native());
  EXPECT_TRUE(rec.events.empty());  // delivered from poll(), not from start()
  ASSERT_TRUE(hp.poll(0));
  backend.plug(dev(3, 0x1111, 0x2222, "X"));  // another product
  backend.plug(dev(4, 0x1234, 0x5678, "B"));
  backend.unplug("1:2");
  ASSERT_TRUE(hp.poll(0));
  EXPECT_EQ(rec.events, (std::vector<Event>{{UsbEvent::arrived, "1:2", "A"},
                                            {UsbEvent::arrived, "1:4", "B"},
                                            {UsbEvent::left, "1:2", "A"}}));
  hp.stop();
  EXPECT_EQ(backend.registrations(), 0u);
}

TEST(UsbHotplug, RescanDiffWhenTheBackendHasNoHotplug) {
  FakeUsbBackend backend(/*hotplug=*/false);
  backend.plug(dev(2, 0x1234, 0x5678, "A"));
  Recorder rec;
  UsbHotplug hp(backend, UsbMatch::parse("1234:5678").value(), rec.fn());
  ASSERT_TRUE(hp.start(/*report_present=*/false));
  EXPECT_FALSE(hp.native());
  ASSERT_TRUE(hp.poll(0));
  EXPECT_TRUE(rec.events.empty());  // already there at start, not reported
  backend.plug(dev(5, 0x1234, 0x5678, "C"));
  backend.plug(dev(6, 0x9999, 0x5678, "D"));
  ASSERT_TRUE(hp.poll(0));
  backend.unplug("1:2");
  backend.plug(dev(2, 0x1234, 0x5678, "E"));  // a different glove at the same address
  ASSERT_TRUE(hp.poll(0));
  EXPECT_EQ(rec.events, (std::vector<Event>{{UsbEvent::arrived, "1:5", "C"},
                                            {UsbEvent::left, "1:2", "A"},
                                            {UsbEvent::arrived, "1:2", "E"}}));
  EXPECT_EQ(backend.handled(), 0u);
}

TEST(UsbHotplug, ReportPresentWorksInRescanModeAndForcedRescan) {
  FakeUsbBackend backend(/*hotplug=*/true);
  backend.plug(dev(2, 0x1234, 0x5678, "A"));
  Recorder rec;
  UsbHotplug hp(backend, UsbMatch::parse("1234:5678/A").value(), rec.fn());
  hp.force_rescan();
  ASSERT_TRUE(hp.start(true));
  EXPECT_FALSE(hp.native());
  EXPECT_EQ(backend.registrations(), 0u);
  ASSERT_TRUE(hp.poll(0));
  EXPECT_EQ(rec.events, (std::vector<Event>{{UsbEvent::arrived, "1:2", "A"}}));
}

TEST(UsbHotplug, PollBeforeStartAndListFailuresAreErrors) {
  FakeUsbBackend backend(false);
  Recorder rec;
  UsbHotplug hp(backend, UsbMatch{}, rec.fn());
  EXPECT_FALSE(hp.poll(0));
  ASSERT_TRUE(hp.start(true));
  backend.fail_list("libusb_get_device_list: LIBUSB_ERROR_IO");
  auto st = hp.poll(0);
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("usb rescan *:*: libusb_get_device_list"), std::string::npos)
      << st.error().message;
}

TEST(LibusbBackend, EnumeratesWhateverIsPresent) {
  auto backend = make_libusb_backend();
  if (!backend) GTEST_SKIP() << "libusb_init failed here: " << backend.error().message;
  auto list = (*backend)->list_devices();
  ASSERT_TRUE(list) << list.error().message;
  for (const auto& d : *list) {
    EXPECT_NE(d.bus, 0) << d.describe();
    EXPECT_FALSE(d.port_path.empty()) << d.describe();
  }
  auto found = UsbEnumerator(**backend).find(UsbMatch::parse("ffff:fffe").value());
  ASSERT_TRUE(found);
  EXPECT_TRUE(found->empty());
}

TEST(LibusbBackend, HotplugRegistersPollsAndDeregisters) {
  auto backend = make_libusb_backend();
  if (!backend) GTEST_SKIP() << "libusb_init failed here: " << backend.error().message;
  if (!(*backend)->has_hotplug()) GTEST_SKIP() << "libusb has no hotplug on this platform (rescan mode is tested on the fake)";
  auto present = (*backend)->list_devices();
  ASSERT_TRUE(present);
  Recorder rec;
  {
    UsbHotplug hp(**backend, UsbMatch{}, rec.fn());
    ASSERT_TRUE(hp.start(/*report_present=*/true));
    EXPECT_TRUE(hp.native());
    ASSERT_TRUE(hp.poll(10 * core::kNsPerMs));
  }
  // Every device present was reported as arrived (none on a machine without USB).
  EXPECT_EQ(rec.events.size(), present->size());
}

TEST(LibusbBackend, FindsTheDeviceNamedInGraspdTestUsb) {
  const char* want = std::getenv("GRASPD_TEST_USB");
  if (!want) GTEST_SKIP() << "set GRASPD_TEST_USB=VVVV:PPPP[/SERIAL] to test against a real USB device";
  auto backend = make_libusb_backend();
  ASSERT_TRUE(backend) << backend.error().message;
  auto match = UsbMatch::parse(want);
  ASSERT_TRUE(match) << match.error().message;
  auto one = UsbEnumerator(**backend).find_one(*match);
  ASSERT_TRUE(one) << one.error().message;
  EXPECT_TRUE(match->matches(*one));
}

}  // namespace
}  // namespace graspd::drivers::transport
