// The device manager: opens the glove and the exoskeleton named by graspd.toml (a path, a udev symlink, or a USB
// VID:PID + serial resolved to its tty through libusb and sysfs), runs each driver on a thread of its own, and
// keeps it running across unplugs: a device that disappears is reported LOST, retried (RECONNECTING) and reported
// CONNECTED again when it comes back, with no restart. Samples and DeviceStatus events go to callbacks.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "core/result.hpp"
#include "core/samples.hpp"
#include "core/time.hpp"
#include "capture/device_config.hpp"
#include "capture/device_manager_log.hpp"
#include "drivers/device.hpp"
#include "drivers/transport/capture.hpp"
#include "drivers/transport/transport.hpp"
#include "graspd/v1/graspd.pb.h"

namespace graspd::capture {

// One chunk of a device's wire traffic, either way, as the transport moved it (the start-up exchange included).
// The views are valid only during the callback.
struct RawChunk {
  std::string_view device;                     // the device's name in graspd.toml ("glove")
  std::string_view kind;                       // cyberglove | gypsy
  drivers::transport::Direction direction = drivers::transport::Direction::from_device;
  std::span<const std::uint8_t> bytes;         // serial: the bytes; CAN: the frame's data
  core::Nanos host_ns = 0;                     // read: arrival; write: when the write returned
  bool is_can = false;                         // CAN: can_id / can_extended are set
  std::uint32_t can_id = 0;
  bool can_extended = false;
};

struct DeviceCallbacks {
  std::function<void(const core::GloveSample&)> on_glove;   // called on the glove's thread
  std::function<void(const core::ExoSample&)> on_exo;       // called on the exoskeleton's thread
  std::function<void(const graspd::v1::DeviceStatus&)> on_status;  // any device thread
  std::function<void(const RawChunk&)> on_raw;              // the device's own thread, inside the read / write
};

// Opens the CAN transport of a device with transport = "can" (tests inject one that plays a candump capture).
using CanTransportFactory =
    std::function<core::Result<std::unique_ptr<drivers::transport::CanTransport>>(const DeviceConfig& device)>;

// SocketCAN on device.can_interface with device.can_filters (the default factory).
core::Result<std::unique_ptr<drivers::transport::CanTransport>> open_socket_can(const DeviceConfig& device);

struct DeviceManagerOptions {
  core::Nanos retry_ns = 250 * core::kNsPerMs;        // between attempts to find / open a device that is absent
  core::Nanos health_period_ns = core::kNsPerSec;     // a CONNECTED status with fresh counters this often
  std::string dev_root = "/dev";                      // udev_symlink is relative to this
  std::string sysfs_root = "/sys";                    // USB device → tty lookup
  int realtime_priority = 0;                          // SCHED_FIFO for the reader threads (0 = leave alone)
  CanTransportFactory can_factory = open_socket_can;  // the exoskeleton with transport = "can"
};

// The tty of a USB device found by sysfs: <sysfs_root>/bus/usb/devices/<port_path>:*/{ttyUSB*,tty/ttyACM*}.
core::Result<std::string> usb_tty_for_port(const std::string& sysfs_root, const std::string& dev_root,
                                           const std::string& port_path);

// The path to open for a device now: path as is, dev_root/udev_symlink, or the USB device's tty (libusb
// enumeration by VID:PID and serial, then sysfs). Errors name the device and the step.
core::Result<std::string> resolve_device_path(const DeviceConfig& device, const DeviceManagerOptions& options);

class DeviceManager {
 public:
  DeviceManager(std::vector<DeviceConfig> devices, DeviceCallbacks callbacks, DeviceManagerOptions options = {});
  ~DeviceManager();
  DeviceManager(const DeviceManager&) = delete;
  DeviceManager& operator=(const DeviceManager&) = delete;

  // Starts one thread per configured device (cyberglove | gypsy; others fail naming the key). Never blocks on
  // a device: an absent device is retried on its thread every retry_ns. Each failed attempt counts in the
  // device's health.errors; the first is logged at warn naming the device, its path and the reason, repeats of
  // the same reason after 2, 4, 8 ... attempts (at least every 5 minutes), and the recovery once at info; each
  // line says the device, its path, the step and the reason once. An exoskeleton whose port stays open while its
  // frames stop is logged by its driver alone (gypsy/silence_log.hpp); its state changes until the first frame
  // after that go to on_status only.
  core::Status start();
  void stop();  // joins the threads; devices are closed (the glove is told to stop streaming)

  // The last status of every device (configuration order).
  std::vector<graspd::v1::DeviceStatus> statuses() const;

 private:
  struct Runner;
  void run(Runner& r);  // the device's thread
  // The device of r's kind over its transport, reporting to this manager; `path` is kept as the port opened.
  std::unique_ptr<drivers::Device> make_device(Runner& r, std::string& path);
  void publish_counters(Runner& r, const drivers::DeviceCounters& counters, const std::string& path);
  // Sets the state and message and sends the status; logs at info when the state changed (and `log`).
  void report(Runner& r, graspd::v1::DeviceState state, const std::string& message, bool log = true);
  void open_failed(Runner& r, const std::string& why);  // an attempt to open (and start) the device failed
  void opened(Runner& r);                               // an attempt succeeded
  void roll_latency(Runner& r);  // the last health period's latency into the status
  bool sleep_for(core::Nanos ns) const;  // false when stopping

  std::vector<DeviceConfig> devices_;
  DeviceCallbacks callbacks_;
  DeviceManagerOptions options_;
  std::vector<std::unique_ptr<Runner>> runners_;
  std::atomic<bool> stopping_{false};
  mutable std::mutex mutex_;
};

}  // namespace graspd::capture
