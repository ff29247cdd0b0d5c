// FakeUsbBackend: in-memory USB devices and hotplug events for tests (see fake_usb.hpp).
#include "drivers/transport/fake_usb.hpp"

#include <algorithm>
#include <cerrno>

namespace graspd::drivers::transport {

void FakeUsbBackend::queue(UsbEvent e, const UsbDeviceInfo& info) {
  for (const auto& [id, reg] : regs_) {
    if (reg.match.matches(info)) pending_.push_back(Pending{id, e, info});
  }
}

void FakeUsbBackend::plug(UsbDeviceInfo info) {
  devices_.push_back(info);
  queue(UsbEvent::arrived, info);
}

void FakeUsbBackend::unplug(const std::string& key) {
  auto it = std::find_if(devices_.begin(), devices_.end(), [&](const UsbDeviceInfo& d) { return d.key() == key; });
  if (it == devices_.end()) return;
  const UsbDeviceInfo gone = *it;
  devices_.erase(it);
  queue(UsbEvent::left, gone);
}

core::Result<std::vector<UsbDeviceInfo>> FakeUsbBackend::list_devices() {
  if (!list_error_.empty()) return core::make_error(list_error_, EIO);
  return devices_;
}

core::Result<int> FakeUsbBackend::register_hotplug(const UsbMatch& match, bool enumerate_present, UsbEventFn fn) {
  if (!hotplug_) return core::make_error("hotplug not supported (fake)", ENOTSUP);
  const int id = next_id_++;
  regs_.emplace(id, Reg{match, std::move(fn)});
  if (enumerate_present) {
    for (const auto& d : devices_) {
      if (match.matches(d)) pending_.push_back(Pending{id, UsbEvent::arrived, d});
    }
  }
  return id;
}

void FakeUsbBackend::deregister_hotplug(int handle) {
  regs_.erase(handle);
  std::erase_if(pending_, [handle](const Pending& p) { return p.reg == handle; });
}

core::Status FakeUsbBackend::handle_events(core::Nanos) {
  ++handled_;
  std::vector<Pending> batch;
  batch.swap(pending_);
  for (const auto& p : batch) {
    auto it = regs_.find(p.reg);
    if (it != regs_.end()) it->second.fn(p.event, p.info);
  }
  return core::ok_status();
}

}  // namespace graspd::drivers::transport
