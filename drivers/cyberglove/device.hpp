// The CyberGlove as a drivers::Device (drivers/device.hpp): a Driver per open, its start-up sequence on open(),
// its reconnects inside poll() reported as link changes, and its counts kept across the drivers a device's life
// takes (a loss the driver's own reconnects cannot mend ends one driver; the next open makes the next).
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "drivers/cyberglove/driver.hpp"
#include "drivers/device.hpp"

namespace graspd::drivers::cyberglove {

class GloveDevice final : public drivers::Device {
 public:
  // config.sleep is how the driver waits between its reconnect attempts (the caller's stoppable wait);
  // port_name names the port in link messages (default: the transport's name).
  GloveDevice(TransportOpener opener, DriverConfig config, DeviceListener listener,
              std::function<std::string()> port_name = {});
  ~GloveDevice() override;

  std::string_view kind() const override { return "cyberglove"; }
  bool needs_open() const override { return driver_ == nullptr; }
  core::Status open() override;
  core::Status poll(core::Nanos timeout_ns) override;
  bool streaming() const override { return driver_ != nullptr && driver_->streaming(); }
  DeviceCounters counters() const override;
  std::string port() const override;
  void close() override;

 private:
  void retire();  // the current driver's counts into the earlier ones, then it stops
  std::string port_text() const { return port_name_ ? port_name_() : port(); }

  TransportOpener opener_;
  DriverConfig config_;
  DeviceListener listener_;
  std::function<std::string()> port_name_;
  std::unique_ptr<Driver> driver_;
  std::string last_port_;
  bool had_driver_ = false;     // a later open is a reconnect
  bool announce_ = false;       // the first poll after an open says the handshake was good
  bool lost_reported_ = false;  // the driver's reconnecting: LOST said once per loss
  std::uint64_t reconnects_seen_ = 0;
  DeviceCounters earlier_;      // what the drivers before the current one counted
};

}  // namespace graspd::drivers::cyberglove
