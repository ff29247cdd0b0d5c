// FakeHidBackend: in-memory HID devices for tests (see fake_hid.hpp).
#include "drivers/transport/fake_hid.hpp"

#include <algorithm>
#include <cerrno>

namespace graspd::drivers::transport {
namespace {

class FakeHidDevice final : public HidDevice {
 public:
  explicit FakeHidDevice(std::shared_ptr<FakeHidState> s) : s_(std::move(s)) {}
  int read(std::span<std::uint8_t> into, int timeout_ms) override {
    s_->read_timeouts_ms.push_back(timeout_ms);
    if (s_->unplugged) return -1;
    if (s_->input_reports.empty()) return 0;
    const auto report = std::move(s_->input_reports.front());
    s_->input_reports.pop_front();
    const std::size_t n = std::min(into.size(), report.size());  // hidapi truncates to the buffer
    std::copy_n(report.begin(), n, into.begin());
    return static_cast<int>(n);
  }
  int write(std::span<const std::uint8_t> report) override {
    if (s_->unplugged) return -1;
    s_->output_reports.emplace_back(report.begin(), report.end());
    return static_cast<int>(report.size());
  }
  std::string last_error() override { return s_->unplugged ? "No such device (fake unplugged)" : "Success"; }

 private:
  std::shared_ptr<FakeHidState> s_;
};

}  // namespace

std::shared_ptr<FakeHidState> FakeHidBackend::add_device(HidDeviceInfo info) {
  auto s = std::make_shared<FakeHidState>();
  s->info = std::move(info);
  devices_.push_back(s);
  return s;
}

core::Result<std::vector<HidDeviceInfo>> FakeHidBackend::enumerate(std::uint16_t vendor_id,
                                                                   std::uint16_t product_id) {
  if (!enumerate_error_.empty()) return core::make_error(enumerate_error_, EIO);
  std::vector<HidDeviceInfo> out;
  for (const auto& d : devices_) {
    if (d->unplugged) continue;
    if (vendor_id && d->info.vendor_id != vendor_id) continue;
    if (product_id && d->info.product_id != product_id) continue;
    out.push_back(d->info);
  }
  return out;
}

core::Result<std::unique_ptr<HidDevice>> FakeHidBackend::open_path(const std::string& path) {
  for (const auto& d : devices_) {
    if (d->info.path == path && !d->unplugged) {
      ++d->open_count;
      return std::unique_ptr<HidDevice>(std::make_unique<FakeHidDevice>(d));
    }
  }
  return core::make_error("hid_open_path: no such device (fake)", ENODEV);
}

}  // namespace graspd::drivers::transport
