// The CyberGlove as a drivers::Device (device.hpp).
#include "drivers/cyberglove/device.hpp"

#include <thread>

namespace graspd::drivers::cyberglove {

GloveDevice::GloveDevice(TransportOpener opener, DriverConfig config, DeviceListener listener,
                         std::function<std::string()> port_name)
    : opener_(std::move(opener)), config_(std::move(config)), listener_(std::move(listener)),
      port_name_(std::move(port_name)) {
  std::function<void(core::Nanos)> wait = std::move(config_.sleep);
  if (!wait) wait = [](core::Nanos ns) { std::this_thread::sleep_for(std::chrono::nanoseconds(ns)); };
  // The driver sleeps only between its own reconnect attempts: the link is lost (said once) and being reopened.
  config_.sleep = [this, wait = std::move(wait)](core::Nanos ns) {
    if (listener_.on_link) {
      if (!lost_reported_) listener_.on_link(LinkChange::lost, "stopped streaming (silence, EOF or the port vanished)", true);
      listener_.on_link(LinkChange::reconnecting, "reopening and handshaking again", true);
    }
    lost_reported_ = true;
    wait(ns);
  };
}

GloveDevice::~GloveDevice() { close(); }

core::Status GloveDevice::open() {
  auto driver = std::make_unique<Driver>(opener_, config_);
  if (auto st = driver->start(); !st) return st;
  if (had_driver_) ++earlier_.reconnects;
  had_driver_ = true;
  driver_ = std::move(driver);
  last_port_ = driver_->port();
  announce_ = true;
  lost_reported_ = false;
  reconnects_seen_ = driver_->health().reconnects;
  return core::ok_status();
}

core::Status GloveDevice::poll(core::Nanos timeout_ns) {
  if (!driver_) return core::make_error("cyberglove: not open (open() first)");
  if (announce_) {
    announce_ = false;
    if (listener_.on_link) listener_.on_link(LinkChange::connected, "handshake ok on " + port_text(), true);
  }
  auto s = driver_->next_sample(timeout_ns);
  if (!s) {
    retire();
    return s.error();
  }
  last_port_ = driver_->port();
  if (const std::uint64_t n = driver_->health().reconnects; n != reconnects_seen_) {
    reconnects_seen_ = n;
    lost_reported_ = false;
    if (listener_.on_link) listener_.on_link(LinkChange::connected, "reconnected on " + port_text(), true);
  }
  if (s->has_value() && listener_.on_glove) listener_.on_glove((**s).core());
  return core::ok_status();
}

DeviceCounters GloveDevice::counters() const {
  DeviceCounters c = earlier_;
  c.rate_hz = 0.0;
  if (!driver_) return c;
  const DriverHealth& h = driver_->health();
  c.rate_hz = h.rate_hz;
  c.samples += h.records;
  c.resyncs += h.resyncs;
  c.discarded_bytes += h.discarded_bytes;
  c.errors += h.errors + h.bad_records;
  c.reconnects += h.reconnects;
  return c;
}

std::string GloveDevice::port() const { return driver_ ? driver_->port() : last_port_; }

void GloveDevice::retire() {
  if (!driver_) return;
  earlier_ = counters();
  earlier_.rate_hz = 0.0;
  last_port_ = driver_->port();
  driver_->stop();
  driver_.reset();
}

void GloveDevice::close() { retire(); }

}  // namespace graspd::drivers::cyberglove
