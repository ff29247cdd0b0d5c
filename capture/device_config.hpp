// One device the capture pipeline runs: which driver, how it is found (a path, a udev symlink or a USB VID:PID +
// serial) and its transport settings. graspd reads them from graspd.toml's [[device]] entries; graspctl makes them
// from its --glove / --exo options.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace graspd::capture {

// How a device is found: exactly one of path, udev_symlink, usb.
struct DeviceConfig {
  std::string name;                  // "glove", "exo": the name clients see
  std::string kind;                  // cyberglove | gypsy
  std::string path;                  // a device node (/dev/ttyUSB0) or any path; or empty
  std::string udev_symlink;          // a name under /dev from the udev rules (graspd/cyberglove); or empty
  std::optional<std::uint16_t> usb_vid, usb_pid;  // USB id, with usb_serial
  std::string usb_serial;
  std::uint32_t baud = 115200;
  double rate_hz = 100.0;            // cyberglove: the sample rate the driver sets (T command), 1..120
  int exo_rate_hz = 120;             // gypsy: its nominal frame rate (device time = frame counter / rate)
  std::string transport = "serial";  // serial | can (the gypsy only); "can" when can_interface is set
  std::string can_interface;         // transport = can: the SocketCAN interface ("can0"); or empty
  struct CanFilter {                 // CAN_RAW_FILTER: a frame passes when (id & mask) == (filter id & mask)
    std::uint32_t id = 0;
    std::uint32_t mask = 0x7FF;
    bool extended = false;           // 29-bit ids (written with 8 hex digits or > 0x7FF)
  };
  std::vector<CanFilter> can_filters;  // none = every frame on the interface
  std::uint32_t can_base_id = 0x300;   // the Gypsy's sync id; its groups follow (drivers/gypsy/codec.hpp)
  std::uint32_t can_channels = 18;     // channels per exoskeleton frame (1..48)

  // The device path to open, or the USB selector as text for messages ("usb 0403:6001 serial FT1").
  std::string selector() const;
};

}  // namespace graspd::capture
