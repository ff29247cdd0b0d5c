// USB device discovery through libusb: a small backend seam (UsbBackend) with the real libusb-1.0 implementation
// and a fake for tests; UsbEnumerator (find by VID:PID and serial number) and UsbHotplug (arrival/departure
// events, from libusb hotplug where the platform has it, else by diffing rescans).
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/result.hpp"
#include "core/time.hpp"

namespace graspd::drivers::transport {

struct UsbDeviceInfo {
  std::uint8_t bus = 0;
  std::uint8_t address = 0;
  std::string port_path;        // "bus-port.port…", e.g. "1-2.3" (stable across re-plugs into the same socket)
  std::uint16_t vendor_id = 0;
  std::uint16_t product_id = 0;
  std::uint16_t bcd_device = 0;
  std::uint8_t device_class = 0;
  std::uint8_t num_configurations = 0;
  std::string manufacturer;     // string descriptors: empty when absent or the device could not be opened
  std::string product;
  std::string serial_number;

  std::string key() const;      // "bus:address", unique among devices present at one time
  std::string describe() const; // "1-2.3 046d:c52b serial ABC (Logitech USB Receiver)"
};

// Which devices: any field unset matches anything.
struct UsbMatch {
  std::optional<std::uint16_t> vendor_id;
  std::optional<std::uint16_t> product_id;
  std::optional<std::string> serial_number;

  bool matches(const UsbDeviceInfo& info) const;
  // "VVVV:PPPP" or "VVVV:PPPP/SERIAL" (hex ids; "*" for either id matches any). Errors name the token.
  static core::Result<UsbMatch> parse(std::string_view text);
};

enum class UsbEvent { arrived, left };
using UsbEventFn = std::function<void(UsbEvent event, const UsbDeviceInfo& info)>;

class UsbBackend {
 public:
  virtual ~UsbBackend() = default;
  // Every device with its descriptors (string descriptors read when the device can be opened).
  virtual core::Result<std::vector<UsbDeviceInfo>> list_devices() = 0;
  virtual bool has_hotplug() const = 0;
  // Native hotplug; events for matching devices are delivered from inside handle_events() (never from inside
  // this call). enumerate_present: devices already there are reported as arrived too. Returns a handle.
  virtual core::Result<int> register_hotplug(const UsbMatch& match, bool enumerate_present, UsbEventFn fn) = 0;
  virtual void deregister_hotplug(int handle) = 0;
  // Waits up to timeout_ns for events and delivers them.
  virtual core::Status handle_events(core::Nanos timeout_ns) = 0;
};

// The real backend on libusb-1.0 (its own libusb context). Fails with a message when libusb_init fails.
core::Result<std::unique_ptr<UsbBackend>> make_libusb_backend();

class UsbEnumerator {
 public:
  explicit UsbEnumerator(UsbBackend& backend) : backend_(backend) {}
  core::Result<std::vector<UsbDeviceInfo>> find(const UsbMatch& match);
  // Exactly one match expected; errors say "no device VVVV:PPPP[/serial]" or list the candidates.
  core::Result<UsbDeviceInfo> find_one(const UsbMatch& match);

 private:
  UsbBackend& backend_;
};

// Delivers arrived/left events for devices that match, from inside poll(). start() registers native hotplug
// when the backend has it (libusb_has_capability(LIBUSB_CAP_HAS_HOTPLUG)), otherwise takes a first snapshot.
// poll(timeout): native — waits up to timeout for libusb events; rescan — lists the devices now and reports the
// difference to the last snapshot, and when nothing changed and timeout > 0, sleeps the timeout and rescans
// once more (so a loop of poll(1 s) rescans about every second). With report_present, devices already
// there at start() are reported as arrived on the first poll (both modes). stop() deregisters; the destructor
// stops.
class UsbHotplug {
 public:
  UsbHotplug(UsbBackend& backend, UsbMatch match, UsbEventFn fn);
  ~UsbHotplug();
  UsbHotplug(const UsbHotplug&) = delete;
  UsbHotplug& operator=(const UsbHotplug&) = delete;

  core::Status start(bool report_present = true);
  core::Status poll(core::Nanos timeout_ns);
  void stop();
  bool native() const { return native_; }
  // Force rescan mode even when the backend has native hotplug (call before start()).
  void force_rescan() { force_rescan_ = true; }

 private:
  core::Status rescan();
  UsbBackend& backend_;
  UsbMatch match_;
  UsbEventFn fn_;
  bool started_ = false;
  bool native_ = false;
  bool force_rescan_ = false;
  bool changed_ = false;  // the last rescan reported something
  int handle_ = -1;
  std::map<std::string, UsbDeviceInfo> known_;  // rescan mode: key() → info
};

}  // namespace graspd::drivers::transport
