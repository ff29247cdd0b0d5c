// The device manager's lookup of a device's path: as configured, a udev symlink under dev_root, or the tty of a
// USB device found by VID:PID (+ serial) through libusb and then sysfs.
#include <algorithm>
#include <filesystem>

#include "capture/device_manager.hpp"
#include "drivers/transport/usb.hpp"

namespace graspd::capture {

namespace fs = std::filesystem;
namespace tp = drivers::transport;

core::Result<std::string> usb_tty_for_port(const std::string& sysfs_root, const std::string& dev_root,
                                           const std::string& port_path) {
  const fs::path devices = fs::path(sysfs_root) / "bus/usb/devices";
  std::error_code ec;
  std::vector<std::string> found;
  for (const auto& entry : fs::directory_iterator(devices, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(port_path + ":", 0) != 0) continue;  // the device's interfaces: "1-2.3:1.0"
    for (const auto& sub : fs::directory_iterator(entry.path(), ec)) {
      const std::string s = sub.path().filename().string();
      if (s.rfind("ttyUSB", 0) == 0) found.push_back(s);
      if (s == "tty") {
        for (const auto& t : fs::directory_iterator(sub.path(), ec)) found.push_back(t.path().filename().string());
      }
    }
  }
  if (ec && found.empty()) return core::make_error("sysfs " + devices.string() + ": " + ec.message());
  if (found.empty()) return core::make_error("USB device at port " + port_path + " has no tty under " + devices.string());
  std::sort(found.begin(), found.end());
  return (fs::path(dev_root) / found.front()).string();
}

core::Result<std::string> resolve_device_path(const DeviceConfig& d, const DeviceManagerOptions& options) {
  if (!d.path.empty()) return d.path;
  if (!d.udev_symlink.empty()) {
    const fs::path p = fs::path(options.dev_root) / d.udev_symlink;
    std::error_code ec;
    if (!fs::exists(p, ec)) return core::make_error("device " + d.name + ": udev symlink " + p.string() + " is absent");
    return p.string();
  }
  if (d.usb_vid && d.usb_pid) {
    auto backend = tp::make_libusb_backend();
    if (!backend) return core::make_error("device " + d.name + ": libusb: " + backend.error().message);
    tp::UsbMatch match;
    match.vendor_id = d.usb_vid;
    match.product_id = d.usb_pid;
    if (!d.usb_serial.empty()) match.serial_number = d.usb_serial;
    tp::UsbEnumerator enumerator(**backend);
    auto info = enumerator.find_one(match);
    if (!info) return core::make_error("device " + d.name + ": " + info.error().message);
    auto tty = usb_tty_for_port(options.sysfs_root, options.dev_root, info->port_path);
    if (!tty) return core::make_error("device " + d.name + ": " + tty.error().message);
    return *tty;
  }
  return core::make_error("device " + d.name + ": none of path, udev_symlink, usb_vid/usb_pid is set");
}

}  // namespace graspd::capture
