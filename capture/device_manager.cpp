// The device manager: one reader thread per device with reconnects, the DeviceStatus events that tell clients
// what happened, and the log of devices that cannot be opened (device_manager_log.hpp). Lookup: device_manager_lookup.cpp.
#include "capture/device_manager.hpp"
#include "capture/thread_name.hpp"

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <filesystem>
#include <optional>
#include <thread>

#include <spdlog/spdlog.h>

#include "drivers/cyberglove/device.hpp"
#include "drivers/gypsy/device.hpp"
#include "drivers/transport/can.hpp"
#include "drivers/transport/serial.hpp"
#include "drivers/transport/tap.hpp"
#include "drivers/transport/usb.hpp"

namespace graspd::capture {

namespace fs = std::filesystem;
namespace cg = drivers::cyberglove;
namespace gy = drivers::gypsy;
namespace tp = drivers::transport;
using core::Nanos;
using graspd::v1::DeviceState;

// Arrival-to-taken latency of a device's samples over one health period (DeviceHealth.latency_ns / _max_ns).
struct LatencyWindow {
  Nanos sum_ns = 0, max_ns = 0;
  std::uint64_t count = 0;
  void add(Nanos ns) {
    sum_ns += ns;
    max_ns = std::max(max_ns, ns);
    ++count;
  }
  // Writes the period's figures into the health and starts a new period.
  void roll(graspd::v1::DeviceHealth& h) {
    h.set_latency_ns(count ? sum_ns / static_cast<Nanos>(count) : 0);
    h.set_latency_max_ns(max_ns);
    *this = {};
  }
};

struct DeviceManager::Runner {
  DeviceConfig config;
  LatencyWindow latency;  // the device's own thread only
  std::thread thread;
  graspd::v1::DeviceStatus status;  // guarded by DeviceManager::mutex_
  bool ever_connected = false;
  OpenFailureLog open_log;            // the device's own thread only
  std::uint64_t open_failures = 0;    // failed attempts to open the device (in status.health.errors)
};

DeviceManager::DeviceManager(std::vector<DeviceConfig> devices, DeviceCallbacks callbacks, DeviceManagerOptions options)
    : devices_(std::move(devices)), callbacks_(std::move(callbacks)), options_(std::move(options)) {}

DeviceManager::~DeviceManager() { stop(); }

core::Status DeviceManager::start() {
  for (const DeviceConfig& d : devices_) {
    if (d.kind != "cyberglove" && d.kind != "gypsy") {
      return core::make_error("devices." + d.name + ".kind: '" + d.kind + "' is not cyberglove or gypsy");
    }
    if (d.transport == "can" && d.kind != "gypsy") {
      return core::make_error("devices." + d.name + ".transport: only the gypsy speaks CAN");
    }
    if (d.transport == "can" && !options_.can_factory) {
      return core::make_error("devices." + d.name + ".transport: can, but this device manager has no CAN factory");
    }
  }
  stopping_.store(false);
  for (const DeviceConfig& d : devices_) {
    auto r = std::make_unique<Runner>();
    r->config = d;
    r->status.set_device(d.name);
    r->status.set_kind(d.kind);
    r->status.set_path(d.selector());
    r->status.set_state(graspd::v1::DEVICE_STATE_OFFLINE);
    runners_.push_back(std::move(r));
  }
  for (auto& r : runners_) {
    Runner* raw = r.get();
    raw->thread = std::thread([this, raw] {
      name_this_thread("dev " + raw->config.name);
      if (options_.realtime_priority > 0) {
        sched_param sp{};
        sp.sched_priority = options_.realtime_priority;
        (void)pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
      }
      run(*raw);
    });
  }
  return core::Ok{};
}

void DeviceManager::stop() {
  stopping_.store(true);
  for (auto& r : runners_) {
    if (r->thread.joinable()) r->thread.join();
  }
}

std::vector<graspd::v1::DeviceStatus> DeviceManager::statuses() const {
  std::lock_guard lock(mutex_);
  std::vector<graspd::v1::DeviceStatus> out;
  for (const auto& r : runners_) out.push_back(r->status);
  return out;
}

bool DeviceManager::sleep_for(Nanos ns) const {
  const Nanos end = core::monotonic_now_ns() + ns;
  while (!stopping_.load()) {
    const Nanos left = end - core::monotonic_now_ns();
    if (left <= 0) return true;
    std::this_thread::sleep_for(std::chrono::nanoseconds(std::min<Nanos>(left, 20 * core::kNsPerMs)));
  }
  return false;
}

void DeviceManager::roll_latency(Runner& r) {
  std::lock_guard lock(mutex_);
  r.latency.roll(*r.status.mutable_health());
}

void DeviceManager::report(Runner& r, DeviceState state, const std::string& message, bool log) {
  graspd::v1::DeviceStatus copy;
  {
    std::lock_guard lock(mutex_);
    const bool changed = r.status.state() != state;
    r.status.set_state(state);
    r.status.set_message(message);
    r.status.set_t_ns(core::monotonic_now_ns());
    if (state == graspd::v1::DEVICE_STATE_CONNECTED) r.ever_connected = true;
    copy = r.status;
    if (changed && log) {
      spdlog::info("device {} ({}): {}: {}", r.config.name, r.status.path(), graspd::v1::DeviceState_Name(state),
                   without_path(message, r.status.path()));
    }
  }
  if (callbacks_.on_status) callbacks_.on_status(copy);
}

void DeviceManager::open_failed(Runner& r, const std::string& why) {
  std::string path;
  {
    std::lock_guard lock(mutex_);
    ++r.open_failures;
    auto* h = r.status.mutable_health();
    h->set_errors(h->errors() + 1);
    h->set_rate_hz(0.0);
    path = r.status.path();
  }
  const std::string reason = status_reason(why, r.config.kind, r.config.name);
  if (auto line = r.open_log.failed(without_path(reason, path), core::monotonic_now_ns())) {
    spdlog::warn("device {} ({}): {}; retrying every {} ms", r.config.name, path, *line, options_.retry_ns / core::kNsPerMs);
  }
  report(r, r.ever_connected ? graspd::v1::DEVICE_STATE_RECONNECTING : graspd::v1::DEVICE_STATE_OFFLINE, reason,
         /*log=*/false);
}

void DeviceManager::opened(Runner& r) {
  if (auto line = r.open_log.recovered(core::monotonic_now_ns())) {
    std::string path;
    {
      std::lock_guard lock(mutex_);
      path = r.status.path();
    }
    spdlog::info("device {} ({}): {}", r.config.name, path, *line);
  }
}

namespace {

// Hands the tapped chunks of one device to on_raw, naming the device (empty when nobody listens).
tp::TapCallback raw_tap(const DeviceConfig& d, const DeviceCallbacks& callbacks) {
  if (!callbacks.on_raw) return nullptr;
  return [on_raw = callbacks.on_raw, name = d.name, kind = d.kind](const tp::TapChunk& c) {
    RawChunk raw;
    raw.device = name;
    raw.kind = kind;
    raw.direction = c.direction;
    raw.bytes = c.bytes;
    raw.host_ns = c.host_ns;
    raw.is_can = c.is_can;
    raw.can_id = c.can_id;
    raw.can_extended = c.can_extended;
    on_raw(raw);
  };
}

// Opens the device's current path (re-resolved at every attempt, so a symlink or USB tty that moved is followed).
auto serial_opener(const DeviceConfig& d, const DeviceManagerOptions& o, std::string* last_path,
                   tp::TapCallback tap) {
  return [d, o, last_path, tap]() -> core::Result<std::unique_ptr<tp::ByteTransport>> {
    auto path = resolve_device_path(d, o);
    if (!path) return path.error();
    *last_path = *path;
    tp::SerialConfig sc;
    sc.baud = static_cast<int>(d.baud);
    auto port = tp::SerialPort::open(*path, sc);
    if (!port) return port.error();  // "PATH: open: REASON" (transport.hpp): the caller names the device
    if (!tap) return std::unique_ptr<tp::ByteTransport>(std::move(*port));
    return std::unique_ptr<tp::ByteTransport>(std::make_unique<tp::TapByteTransport>(std::move(*port), tap));
  };
}

// Opens the exoskeleton's CAN transport through the factory, tapped for on_raw.
auto can_opener(const DeviceConfig& d, const DeviceManagerOptions& o, tp::TapCallback tap) {
  return [d, factory = o.can_factory, tap]() -> core::Result<std::unique_ptr<tp::CanTransport>> {
    auto can = factory(d);
    if (!can) {  // "IFACE: CALL: REASON" (transport.hpp) becomes "can IFACE: CALL: REASON", the device's selector
      const std::string& why = can.error().message;
      if (why.starts_with(d.can_interface + ": ")) return core::make_error("can " + why, can.error().code);
      return core::make_error("can " + d.can_interface + ": " + why, can.error().code);
    }
    if (!tap) return std::move(*can);
    return std::unique_ptr<tp::CanTransport>(std::make_unique<tp::TapCanTransport>(std::move(*can), tap));
  };
}

DeviceState state_of(drivers::LinkChange c) {
  switch (c) {
    case drivers::LinkChange::connected: return graspd::v1::DEVICE_STATE_CONNECTED;
    case drivers::LinkChange::lost: return graspd::v1::DEVICE_STATE_LOST;
    case drivers::LinkChange::reconnecting: return graspd::v1::DEVICE_STATE_RECONNECTING;
  }
  return graspd::v1::DEVICE_STATE_OFFLINE;
}

}  // namespace

core::Result<std::unique_ptr<tp::CanTransport>> open_socket_can(const DeviceConfig& d) {
  std::vector<tp::CanFilter> filters;
  for (const auto& f : d.can_filters) filters.push_back({f.id, f.mask, f.extended});
  auto can = tp::SocketCanTransport::open(d.can_interface, std::move(filters));
  if (!can) return can.error();
  return std::unique_ptr<tp::CanTransport>(std::move(*can));
}

std::unique_ptr<drivers::Device> DeviceManager::make_device(Runner& r, std::string& path) {
  const DeviceConfig& d = r.config;
  drivers::DeviceListener listener;
  listener.on_glove = [this, &r](const core::GloveSample& s) {
    if (callbacks_.on_glove) callbacks_.on_glove(s);
    r.latency.add(core::monotonic_now_ns() - s.host_ns);
  };
  listener.on_exo = [this, &r](const core::ExoSample& s) {
    if (callbacks_.on_exo) callbacks_.on_exo(s);
    r.latency.add(core::monotonic_now_ns() - s.host_ns);
  };
  listener.on_link = [this, &r](drivers::LinkChange c, const std::string& message, bool log) {
    report(r, state_of(c), c == drivers::LinkChange::lost ? status_reason(message, r.config.kind, r.config.name) : message,
           log);
  };
  auto port_name = [&path] { return path; };
  const tp::TapCallback tap = raw_tap(d, callbacks_);
  if (d.kind == "cyberglove") {
    cg::DriverConfig dc;
    dc.rate_hz = d.rate_hz;
    dc.backoff_initial_ns = 100 * core::kNsPerMs;
    dc.backoff_max_ns = 400 * core::kNsPerMs;
    dc.max_reconnect_attempts = 3;
    dc.sleep = [this](Nanos ns) { (void)sleep_for(ns); };
    return std::make_unique<cg::GloveDevice>(serial_opener(d, options_, &path, tap), dc, std::move(listener),
                                             port_name);
  }
  gy::DriverConfig dc;
  dc.nominal_rate_hz = d.exo_rate_hz;
  dc.backoff_initial_ns = 100 * core::kNsPerMs;
  dc.backoff_max_ns = 400 * core::kNsPerMs;
  if (d.transport == "can") {
    dc.can.base_id = d.can_base_id;
    dc.can.channels = static_cast<int>(d.can_channels);
    path = d.can_interface;
    return gy::ExoDevice::can(d.name, can_opener(d, options_, tap), dc, std::move(listener), port_name);
  }
  return gy::ExoDevice::serial(d.name, serial_opener(d, options_, &path, tap), dc, std::move(listener), port_name);
}

void DeviceManager::publish_counters(Runner& r, const drivers::DeviceCounters& c, const std::string& path) {
  std::lock_guard lock(mutex_);
  auto* h = r.status.mutable_health();
  h->set_rate_hz(c.rate_hz);
  h->set_samples(c.samples);
  h->set_resyncs(c.resyncs);
  h->set_discarded_bytes(c.discarded_bytes);
  h->set_errors(r.open_failures + c.errors);
  h->set_gaps(c.gaps);
  h->set_reconnects(c.reconnects);
  if (!path.empty()) r.status.set_path(path);
}

// One loop for every device: open (retried every retry_ns while it fails), stream, report health every
// health_period_ns while samples arrive; a loss the device could not mend is reported and the device reopened.
void DeviceManager::run(Runner& r) {
  std::string path;  // the port or interface last opened (a symlink or USB tty is resolved again at every open)
  const std::unique_ptr<drivers::Device> device = make_device(r, path);
  Nanos next_health = core::monotonic_now_ns() + options_.health_period_ns;
  while (!stopping_.load()) {
    if (device->needs_open()) {
      if (auto st = device->open(); !st) {
        open_failed(r, st.error().message);
        if (!sleep_for(options_.retry_ns)) break;
        continue;
      }
      if (!path.empty()) {
        std::lock_guard lock(mutex_);
        r.status.set_path(path);
      }
      opened(r);
      next_health = core::monotonic_now_ns() + options_.health_period_ns;
    }
    const core::Status polled = device->poll(20 * core::kNsPerMs);
    publish_counters(r, device->counters(), path);
    if (!polled) {
      report(r, graspd::v1::DEVICE_STATE_LOST, status_reason(polled.error().message, r.config.kind, r.config.name));
      if (!sleep_for(options_.retry_ns)) break;
      continue;
    }
    if (const Nanos now = core::monotonic_now_ns(); device->streaming() && now >= next_health) {
      next_health = now + options_.health_period_ns;
      roll_latency(r);
      report(r, graspd::v1::DEVICE_STATE_CONNECTED, "streaming");
    }
  }
  device->close();
}

}  // namespace graspd::capture
