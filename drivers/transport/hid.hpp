// HID devices through hidapi (hidraw backend): a small backend seam (HidBackend/HidDevice) with the real hidapi
// implementation and a fake for tests, and HidTransport, a ByteTransport of input/output reports.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/result.hpp"
#include "core/time.hpp"
#include "drivers/transport/transport.hpp"

namespace graspd::drivers::transport {

struct HidDeviceInfo {
  std::string path;  // hidraw node, e.g. "/dev/hidraw0"
  std::uint16_t vendor_id = 0;
  std::uint16_t product_id = 0;
  std::string serial_number;
  std::string manufacturer;
  std::string product;
  int interface_number = -1;
  std::uint16_t usage_page = 0;
  std::uint16_t usage = 0;
};

// One open HID device. Return values follow hidapi: bytes moved, 0 for a read timeout, −1 for failure (then
// last_error() says why).
class HidDevice {
 public:
  virtual ~HidDevice() = default;
  virtual int read(std::span<std::uint8_t> into, int timeout_ms) = 0;    // one input report
  virtual int write(std::span<const std::uint8_t> report) = 0;           // report[0] = report id (0 if none)
  virtual std::string last_error() = 0;
};

class HidBackend {
 public:
  virtual ~HidBackend() = default;
  // vendor_id/product_id 0 match any.
  virtual core::Result<std::vector<HidDeviceInfo>> enumerate(std::uint16_t vendor_id, std::uint16_t product_id) = 0;
  virtual core::Result<std::unique_ptr<HidDevice>> open_path(const std::string& path) = 0;
};

// The real backend on hidapi-hidraw (hid_init once; hid_exit never — the library is process-wide).
HidBackend& hidapi_backend();

// Which device to open: by path, or the first enumerated that matches VID:PID (and serial when given).
struct HidSelector {
  std::string path;  // when set, the ids are ignored
  std::uint16_t vendor_id = 0;
  std::uint16_t product_id = 0;
  std::optional<std::string> serial_number;
};

// Contract:
// - read_some(): waits up to timeout_ns for one input report (rounded up to whole ms; negative = forever) and
//   returns its bytes; a report longer than the buffer is handed out over the following reads. A failing read
//   (hidraw's EIO/ENODEV when unplugged) is gone — hidapi gives no errno, the message carries hid_error.
// - write_all(): sends the bytes as ONE output report (first byte = report id); a short write is an error.
// - discard_input(): reads and drops reports that are already queued (0 ms reads), up to 256.
// - name(): "hid:<path>".
class HidTransport final : public ByteTransport {
 public:
  static core::Result<std::unique_ptr<HidTransport>> open(
      HidBackend& backend, const HidSelector& selector,
      const core::Clock& clock = core::MonotonicClock::instance());

  const std::string& name() const override { return name_; }
  IoResult read_some(std::span<std::uint8_t> into, core::Nanos timeout_ns) override;
  IoResult write_all(std::span<const std::uint8_t> bytes) override;
  void discard_input() override;
  const HidDeviceInfo& info() const { return info_; }

  static constexpr std::size_t kMaxReportBytes = 4096;

 private:
  HidTransport(std::unique_ptr<HidDevice> device, HidDeviceInfo info, const core::Clock& clock);
  std::unique_ptr<HidDevice> device_;
  HidDeviceInfo info_;
  std::string name_;
  const core::Clock& clock_;
  std::vector<std::uint8_t> pending_;  // rest of a report larger than the caller's buffer
  std::size_t pending_offset_ = 0;
  core::Nanos pending_host_ns_ = 0;
  bool gone_ = false;
};

}  // namespace graspd::drivers::transport
