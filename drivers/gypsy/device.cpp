// The Gypsy exoskeleton as a drivers::Device (device.hpp).
#include "drivers/gypsy/device.hpp"

namespace graspd::drivers::gypsy {

ExoDevice::ExoDevice(DeviceListener listener, std::function<std::string()> port_name)
    : listener_(std::move(listener)), port_name_(std::move(port_name)) {}

ExoDevice::~ExoDevice() { close(); }

std::unique_ptr<ExoDevice> ExoDevice::serial(std::string name, ByteOpener opener, DriverConfig config,
                                             DeviceListener listener, std::function<std::string()> port_name) {
  std::unique_ptr<ExoDevice> d(new ExoDevice(std::move(listener), std::move(port_name)));
  d->serial_probe_.emplace(std::move(opener));
  d->driver_ = Driver::serial(std::move(name), d->serial_probe_->for_driver(), config);
  return d;
}

std::unique_ptr<ExoDevice> ExoDevice::can(std::string name, CanOpener opener, DriverConfig config,
                                          DeviceListener listener, std::function<std::string()> port_name) {
  std::unique_ptr<ExoDevice> d(new ExoDevice(std::move(listener), std::move(port_name)));
  d->can_probe_.emplace(std::move(opener));
  d->driver_ = Driver::can(std::move(name), d->can_probe_->for_driver(), config);
  return d;
}

bool ExoDevice::needs_open() const {
  const bool kept = can_probe_ ? can_probe_->ready() : serial_probe_->ready();
  return driver_->health().state == LinkState::closed && !kept;
}

core::Status ExoDevice::open() { return can_probe_ ? can_probe_->probe() : serial_probe_->probe(); }

core::Status ExoDevice::poll(core::Nanos /*timeout_ns*/) {
  driver_->poll_once([this](const core::ExoSample& s) {
    if (listener_.on_exo) listener_.on_exo(s);
  });
  const Health& h = driver_->health();
  if (h.state != last_) {
    // While the port is open but silent, the driver's silence log speaks (rarely); these changes are not logged
    // again, up to and including the first frame after it.
    report_change(last_, h, !(in_silence_ || h.silences_since_frame > 0));
    last_ = h.state;
  }
  in_silence_ = h.silences_since_frame > 0;
  return core::ok_status();
}

void ExoDevice::report_change(LinkState was, const Health& h, bool log) {
  if (!listener_.on_link) return;
  const std::string where = port_name_ ? port_name_() : port();
  const auto tell = [&](LinkChange c, const std::string& message) {
    if (c == LinkChange::connected) ever_connected_ = true;
    listener_.on_link(c, message, log);
  };
  switch (h.state) {
    case LinkState::streaming: tell(LinkChange::connected, "frames arriving on " + where); break;
    case LinkState::silent: tell(LinkChange::lost, "silent: no frame"); break;
    case LinkState::closed:
      if (was == LinkState::streaming || was == LinkState::silent) {
        tell(LinkChange::lost, h.last_error.empty() ? "port closed" : h.last_error);
      }
      if (ever_connected_) tell(LinkChange::reconnecting, "waiting to reopen");
      break;
    case LinkState::opened:
      if (ever_connected_) tell(LinkChange::reconnecting, "reopened " + where + ", no frame yet");
      break;
  }
}

DeviceCounters ExoDevice::counters() const {
  const Health& h = driver_->health();
  DeviceCounters c;
  c.rate_hz = h.rate_hz;
  c.samples = h.frames;
  c.resyncs = h.resyncs;
  c.discarded_bytes = h.discarded_bytes;
  c.errors = h.bad_frames + h.open_failures;
  c.gaps = h.gaps;
  c.reconnects = h.reconnects;
  return c;
}

std::string ExoDevice::port() const { return driver_->health().device; }

void ExoDevice::close() {
  if (driver_) driver_->close();
}

}  // namespace graspd::drivers::gypsy
