// FakeUsbBackend: an in-memory UsbBackend for tests — plug and unplug devices, with or without native hotplug.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "drivers/transport/usb.hpp"

namespace graspd::drivers::transport {

class FakeUsbBackend final : public UsbBackend {
 public:
  explicit FakeUsbBackend(bool hotplug = true) : hotplug_(hotplug) {}

  // Devices appear/disappear at once in list_devices(); hotplug events are queued for handle_events().
  void plug(UsbDeviceInfo info);
  void unplug(const std::string& key);  // UsbDeviceInfo::key()
  void fail_list(std::string message) { list_error_ = std::move(message); }
  std::size_t registrations() const { return regs_.size(); }
  std::size_t handled() const { return handled_; }  // handle_events() calls

  core::Result<std::vector<UsbDeviceInfo>> list_devices() override;
  bool has_hotplug() const override { return hotplug_; }
  core::Result<int> register_hotplug(const UsbMatch& match, bool enumerate_present, UsbEventFn fn) override;
  void deregister_hotplug(int handle) override;
  core::Status handle_events(core::Nanos timeout_ns) override;

 private:
  struct Reg {
    UsbMatch match;
    UsbEventFn fn;
  };
  struct Pending {
    int reg;
    UsbEvent event;
    UsbDeviceInfo info;
  };
  void queue(UsbEvent e, const UsbDeviceInfo& info);
  bool hotplug_;
  std::vector<UsbDeviceInfo> devices_;
  std::map<int, Reg> regs_;
  std::vector<Pending> pending_;
  int next_id_ = 1;
  std::size_t handled_ = 0;
  std::string list_error_;
};

}  // namespace graspd::drivers::transport
