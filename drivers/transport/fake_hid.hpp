// FakeHidBackend: an in-memory HidBackend for tests of HID transports and drivers — devices to enumerate, input
// reports to deliver, recorded output reports, unplugging.
#pragma once

#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "drivers/transport/hid.hpp"

namespace graspd::drivers::transport {

// The state of one fake device, shared between the backend (test side) and the opened HidDevice.
struct FakeHidState {
  HidDeviceInfo info;
  std::deque<std::vector<std::uint8_t>> input_reports;  // delivered one per read
  std::vector<std::vector<std::uint8_t>> output_reports;
  std::vector<int> read_timeouts_ms;  // the timeout of every read, for checking the ns → ms conversion
  bool unplugged = false;             // reads and writes fail with −1, like hidraw after removal
  int open_count = 0;
};

class FakeHidBackend final : public HidBackend {
 public:
  std::shared_ptr<FakeHidState> add_device(HidDeviceInfo info);
  void fail_enumerate(std::string message) { enumerate_error_ = std::move(message); }

  core::Result<std::vector<HidDeviceInfo>> enumerate(std::uint16_t vendor_id, std::uint16_t product_id) override;
  core::Result<std::unique_ptr<HidDevice>> open_path(const std::string& path) override;

 private:
  std::vector<std::shared_ptr<FakeHidState>> devices_;
  std::string enumerate_error_;
};

}  // namespace graspd::drivers::transport
