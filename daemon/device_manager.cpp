// The device manager: one reader thread per device with reconnects, the DeviceStatus events that tell clients
// what happened, and the log of devices that cannot be opened (device_manager_log.hpp). Lookup: device_manager_lookup.cpp.
#include "daemon/device_manager.hpp"
#include "daemon/device_manager_probe.hpp"
#include "daemon/thread_name.hpp"

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <filesystem>
#include <optional>
#include <thread>

#include <spdlog/spdlog.h>

#include "drivers/cyberglove/driver.hpp"
#include "drivers/gypsy/driver.hpp"
#include "drivers/transport/can.hpp"
#include "drivers/transport/serial.hpp"
#include "drivers/transport/tap.hpp"
#include "drivers/transport/usb.hpp"

namespace graspd::daemon {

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
  std::uint64_t driver_errors = 0;    // the glove: errors of the drivers before the current one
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
      if (raw->config.kind == "cyberglove") {
        run_glove(*raw);
      } else {
        run_exo(*raw);
      }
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

// The DeviceStatus of the exoskeleton's link going from `was` to h.state.
void report_exo_change(const std::function<void(DeviceState, const std::string&)>& report, const DeviceConfig& d,
                       gy::LinkState was, const gy::Health& h, const std::string& path, bool ever_connected) {
  switch (h.state) {
    case gy::LinkState::streaming: report(graspd::v1::DEVICE_STATE_CONNECTED, "frames arriving on " + path); break;
    case gy::LinkState::silent: report(graspd::v1::DEVICE_STATE_LOST, "silent: no frame"); break;
    case gy::LinkState::closed:
      if (was == gy::LinkState::streaming || was == gy::LinkState::silent) {
        report(graspd::v1::DEVICE_STATE_LOST,
               h.last_error.empty() ? "port closed" : status_reason(h.last_error, d.kind, d.name));
      }
      if (ever_connected) report(graspd::v1::DEVICE_STATE_RECONNECTING, "waiting to reopen");
      break;
    case gy::LinkState::opened:
      if (ever_connected) report(graspd::v1::DEVICE_STATE_RECONNECTING, "reopened " + path + ", no frame yet");
      break;
  }
}

}  // namespace

core::Result<std::unique_ptr<tp::CanTransport>> open_socket_can(const DeviceConfig& d) {
  std::vector<tp::CanFilter> filters;
  for (const auto& f : d.can_filters) filters.push_back({f.id, f.mask, f.extended});
  auto can = tp::SocketCanTransport::open(d.can_interface, std::move(filters));
  if (!can) return can.error();
  return std::unique_ptr<tp::CanTransport>(std::move(*can));
}

void DeviceManager::run_glove(Runner& r) {
  std::string path;
  bool lost_reported = false;
  cg::DriverConfig dc;
  dc.rate_hz = r.config.rate_hz;
  dc.backoff_initial_ns = 100 * core::kNsPerMs;
  dc.backoff_max_ns = 400 * core::kNsPerMs;
  dc.max_reconnect_attempts = 3;
  dc.sleep = [this, &r, &lost_reported](Nanos ns) {
    if (!lost_reported) {
      report(r, graspd::v1::DEVICE_STATE_LOST, "stopped streaming (silence, EOF or the port vanished)");
      lost_reported = true;
    }
    report(r, graspd::v1::DEVICE_STATE_RECONNECTING, "reopening and handshaking again");
    (void)sleep_for(ns);
  };
  // A driver lives from an open to a loss its own reconnects could not mend; the device's counts span them all:
  // what the earlier drivers counted, and each new driver after a loss is one reconnect more.
  std::uint64_t earlier_records = 0, earlier_reconnects = 0, earlier_resyncs = 0, earlier_discarded = 0;
  bool had_driver = false;
  while (!stopping_.load()) {
    cg::Driver driver(serial_opener(r.config, options_, &path, raw_tap(r.config, callbacks_)), dc);
    if (auto st = driver.start(); !st) {
      open_failed(r, st.error().message);
      if (!sleep_for(options_.retry_ns)) break;
      continue;
    }
    if (had_driver) ++earlier_reconnects;
    had_driver = true;
    {
      std::lock_guard lock(mutex_);
      r.status.set_path(path);
    }
    opened(r);
    lost_reported = false;
    report(r, graspd::v1::DEVICE_STATE_CONNECTED, "handshake ok on " + path);
    std::uint64_t reconnects = driver.health().reconnects;
    Nanos next_health = core::monotonic_now_ns() + options_.health_period_ns;
    while (!stopping_.load()) {
      auto s = driver.next_sample(20 * core::kNsPerMs);
      if (!s) {
        report(r, graspd::v1::DEVICE_STATE_LOST, status_reason(s.error().message, r.config.kind, r.config.name));
        break;
      }
      const auto& h = driver.health();
      {
        std::lock_guard lock(mutex_);
        auto* dh = r.status.mutable_health();
        dh->set_rate_hz(h.rate_hz);
        dh->set_samples(earlier_records + h.records);
        dh->set_resyncs(earlier_resyncs + h.resyncs);
        dh->set_discarded_bytes(earlier_discarded + h.discarded_bytes);
        dh->set_errors(r.open_failures + r.driver_errors + h.errors + h.bad_records);
        dh->set_reconnects(earlier_reconnects + h.reconnects);
      }
      if (h.reconnects != reconnects) {
        reconnects = h.reconnects;
        lost_reported = false;
        report(r, graspd::v1::DEVICE_STATE_CONNECTED, "reconnected on " + path);
      }
      if (s->has_value()) {
        const cg::GloveSample& g = **s;
        core::GloveSample c;
        c.host_ns = g.host_ns;
        c.device_ns = g.device_ns;
        c.ticks = g.ticks;
        if (g.record.status) c.status = g.record.status_byte;
        c.sensors = static_cast<std::uint8_t>(std::min<std::size_t>(g.record.count, core::kMaxGloveSensors));
        std::copy_n(g.record.raw.begin(), c.sensors, c.raw.begin());
        if (callbacks_.on_glove) callbacks_.on_glove(c);
        r.latency.add(core::monotonic_now_ns() - c.host_ns);
      }
      if (const Nanos now = core::monotonic_now_ns(); now >= next_health) {
        next_health = now + options_.health_period_ns;
        roll_latency(r);
        report(r, graspd::v1::DEVICE_STATE_CONNECTED, "streaming");
      }
    }
    r.driver_errors += driver.health().errors + driver.health().bad_records;
    earlier_records += driver.health().records;
    earlier_reconnects += driver.health().reconnects;
    earlier_resyncs += driver.health().resyncs;
    earlier_discarded += driver.health().discarded_bytes;
    driver.stop();
    if (!stopping_.load() && !sleep_for(options_.retry_ns)) break;
  }
}

void DeviceManager::run_exo(Runner& r) {
  std::string path;
  gy::DriverConfig dc;
  dc.backoff_initial_ns = 100 * core::kNsPerMs;
  dc.backoff_max_ns = 400 * core::kNsPerMs;
  // The device manager opens the port itself while the link is closed, so that an absent device is retried and
  // logged here (open_failed), not by the driver at every attempt; the driver's open takes the opened port.
  std::optional<ProbedOpener<tp::ByteTransport>> serial_probe;  // before the driver: it holds their openers
  std::optional<ProbedOpener<tp::CanTransport>> can_probe;
  std::unique_ptr<gy::Driver> driver;
  if (r.config.transport == "can") {
    dc.can.base_id = r.config.can_base_id;
    dc.can.channels = static_cast<int>(r.config.can_channels);
    path = r.config.can_interface;
    can_probe.emplace(can_opener(r.config, options_, raw_tap(r.config, callbacks_)));
    driver = gy::Driver::can(r.config.name, can_probe->for_driver(), dc);
  } else {
    serial_probe.emplace(serial_opener(r.config, options_, &path, raw_tap(r.config, callbacks_)));
    driver = gy::Driver::serial(r.config.name, serial_probe->for_driver(), dc);
  }
  const auto probe = [&]() { return can_probe ? can_probe->probe() : serial_probe->probe(); };
  gy::LinkState last = gy::LinkState::closed;
  bool in_silence = false;  // the driver's last health had silences since the last frame
  Nanos next_health = core::monotonic_now_ns() + options_.health_period_ns;
  const auto sink = [this, &r](const core::ExoSample& s) {
    if (callbacks_.on_exo) callbacks_.on_exo(s);
    r.latency.add(core::monotonic_now_ns() - s.host_ns);
  };
  while (!stopping_.load()) {
    if (driver->health().state == gy::LinkState::closed && !(can_probe ? can_probe->ready() : serial_probe->ready())) {
      if (auto st = probe(); !st) {
        open_failed(r, st.error().message);
        if (!sleep_for(options_.retry_ns)) break;
        continue;
      }
      if (!path.empty()) {
        std::lock_guard lock(mutex_);
        r.status.set_path(path);
      }
      opened(r);
    }
    driver->poll_once(sink);
    const gy::Health& h = driver->health();
    {
      std::lock_guard lock(mutex_);
      auto* dh = r.status.mutable_health();
      dh->set_rate_hz(h.rate_hz);
      dh->set_samples(h.frames);
      dh->set_resyncs(h.resyncs);
      dh->set_discarded_bytes(h.discarded_bytes);
      dh->set_errors(r.open_failures + h.bad_frames + h.open_failures);
      dh->set_gaps(h.gaps);
      dh->set_reconnects(h.reconnects);
      if (!path.empty()) r.status.set_path(path);
    }
    const Nanos now = core::monotonic_now_ns();
    if (h.state != last) {
      // While the port is open but silent, the driver's silence log speaks (rarely); these changes only go to
      // clients, up to and including the first frame after it.
      const bool quiet = in_silence || h.silences_since_frame > 0;
      const auto tell = [&](DeviceState state, const std::string& message) { report(r, state, message, !quiet); };
      report_exo_change(tell, r.config, last, h, path, r.ever_connected);
      last = h.state;
    } else if (h.state == gy::LinkState::streaming && now >= next_health) {
      next_health = now + options_.health_period_ns;
      roll_latency(r);
      report(r, graspd::v1::DEVICE_STATE_CONNECTED, "streaming");
    }
    in_silence = h.silences_since_frame > 0;
  }
  driver->close();
}

}  // namespace graspd::daemon
