// DeviceConfig's selector text (device_config.hpp).
#include "capture/device_config.hpp"

#include <fmt/format.h>

namespace graspd::capture {

std::string DeviceConfig::selector() const {
  if (!path.empty()) return path;
  if (!udev_symlink.empty()) return "/dev/" + udev_symlink;
  if (!can_interface.empty()) return "can " + can_interface;
  if (usb_vid && usb_pid) return fmt::format("usb {:04x}:{:04x} serial {}", *usb_vid, *usb_pid, usb_serial);
  return "";
}

}  // namespace graspd::capture
