// The Gypsy exoskeleton as a drivers::Device (drivers/device.hpp), over serial or CAN. open() opens the
// transport (kept for the driver's next open, gypsy/probed_opener.hpp), so an absent suit is retried and logged by
// whoever runs the device, not by the driver at every attempt; poll() is one driver step, and the link's state
// changes become link changes: streaming → connected, silent or closed → lost, reopening → reconnecting.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "drivers/device.hpp"
#include "drivers/gypsy/driver.hpp"
#include "drivers/gypsy/probed_opener.hpp"

namespace graspd::drivers::gypsy {

class ExoDevice final : public drivers::Device {
 public:
  // `name` names the device in the driver's messages; port_name names the port in link messages (default: the
  // transport's name).
  static std::unique_ptr<ExoDevice> serial(std::string name, ByteOpener opener, DriverConfig config,
                                           DeviceListener listener, std::function<std::string()> port_name = {});
  static std::unique_ptr<ExoDevice> can(std::string name, CanOpener opener, DriverConfig config,
                                        DeviceListener listener, std::function<std::string()> port_name = {});
  ~ExoDevice() override;

  std::string_view kind() const override { return "gypsy"; }
  bool needs_open() const override;
  core::Status open() override;
  // One driver step: returns within about the driver's read_timeout_ns (the suit streams; nothing waits for it).
  core::Status poll(core::Nanos timeout_ns) override;
  bool streaming() const override { return driver_->health().state == LinkState::streaming; }
  DeviceCounters counters() const override;
  std::string port() const override;
  void close() override;

  const Health& health() const { return driver_->health(); }

 private:
  ExoDevice(DeviceListener listener, std::function<std::string()> port_name);
  void report_change(LinkState was, const Health& h, bool log);

  DeviceListener listener_;
  std::function<std::string()> port_name_;
  std::optional<ProbedOpener<transport::ByteTransport>> serial_probe_;  // before the driver: it holds their openers
  std::optional<ProbedOpener<transport::CanTransport>> can_probe_;
  std::unique_ptr<Driver> driver_;
  LinkState last_ = LinkState::closed;
  bool in_silence_ = false;      // the driver's last health had silences since the last frame
  bool ever_connected_ = false;  // a loss after this is followed by reconnecting
};

}  // namespace graspd::drivers::gypsy
