// graspctl fuse --glove-port P --exo-port Q | --exo-can IFACE | --exo-can-replay CANDUMP: both live drivers (one
// thread each) feeding one Fuser; frames are printed as they become ready. Stops on Ctrl-C / SIGTERM or after
// --seconds.
#include "tools/graspctl/cmd_fusion_live.hpp"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <iostream>
#include <mutex>
#include <thread>

#include "drivers/cyberglove/driver.hpp"
#include "drivers/gypsy/driver.hpp"
#include "drivers/transport/can.hpp"
#include "drivers/transport/candump.hpp"
#include "tools/graspctl/cyberglove_live.hpp"

namespace graspd::tools {
namespace {

namespace cg = drivers::cyberglove;
namespace gy = drivers::gypsy;
namespace tp = drivers::transport;
using core::Nanos;

// Ctrl-C / SIGTERM, and stop(): the flag both reader threads watch.
std::atomic<bool>& g_stop = cyberglove_cli::stop_requested();

struct Inbox {
  mutable std::mutex mu;
  std::vector<core::GloveSample> glove;
  std::vector<core::ExoSample> exo;
  std::string error;  // a driver that gave up
};

void glove_thread(const std::string& port, Inbox& inbox) {
  cg::Driver driver(cyberglove_cli::serial_opener(port), cg::DriverConfig{});
  if (auto st = driver.start(); !st) {
    std::lock_guard lock(inbox.mu);
    inbox.error = "--glove-port " + port + ": " + st.error().message;
    g_stop.store(true);
    return;
  }
  while (!g_stop.load()) {
    auto s = driver.next_sample(20 * core::kNsPerMs);
    if (!s) {
      std::lock_guard lock(inbox.mu);
      inbox.error = "--glove-port " + port + ": " + s.error().message;
      g_stop.store(true);
      break;
    }
    if (s->has_value()) {
      std::lock_guard lock(inbox.mu);
      const cg::GloveSample& g = **s;
      inbox.glove.push_back(g.core());
    }
  }
  driver.stop();
}

// A candump log played at its own pace from the first open on (host times: now + the log's offsets); reopening
// after its end fails (the driver retries with backoff) instead of starting it over.
gy::CanOpener replay_opener(const std::string& path) {
  auto opened = std::make_shared<bool>(false);
  return [path, opened]() -> core::Result<std::unique_ptr<tp::CanTransport>> {
    if (*opened) return core::make_error(path + ": end of log");
    auto log = tp::load_candump(path);
    if (!log) return log.error();
    if (log->empty()) return core::make_error(path + ": no frames");
    *opened = true;
    tp::ReplayOptions o;
    o.pacing = tp::ReplayPacing::timed;
    o.host_base_ns = core::monotonic_now_ns() - log->front().time_ns;
    return std::unique_ptr<tp::CanTransport>(std::make_unique<tp::CandumpReplay>(std::move(*log), path, o));
  };
}

gy::CanOpener socketcan_opener(const ExoInput& exo) {
  // Only the frame set's ids (docs/device-gypsy.md "CAN frame set"): the sync at base, the groups of its channels
  // after it.
  std::vector<tp::CanFilter> filters;
  const auto groups = static_cast<std::uint32_t>((std::max(exo.can.channels, 1) + 3) / 4);
  for (std::uint32_t id = exo.can.base_id; id <= exo.can.base_id + groups; ++id) filters.push_back({id, 0x7FF, false});
  return [iface = exo.can_interface, filters]() -> core::Result<std::unique_ptr<tp::CanTransport>> {
    auto t = tp::SocketCanTransport::open(iface, filters);
    if (!t) return t.error();
    return std::unique_ptr<tp::CanTransport>(std::move(t.value()));
  };
}

std::unique_ptr<gy::Driver> exo_driver(const ExoInput& exo) {
  gy::DriverConfig cfg;
  cfg.nominal_rate_hz = exo.rate_hz;
  cfg.can = exo.can;
  if (!exo.can_interface.empty()) return gy::Driver::can(exo.can_interface, socketcan_opener(exo), cfg);
  if (!exo.can_replay.empty()) return gy::Driver::can(exo.can_replay, replay_opener(exo.can_replay), cfg);
  return gy::Driver::serial(exo.serial_port, cyberglove_cli::serial_opener(exo.serial_port), cfg);
}

void exo_thread(const ExoInput& exo, Inbox& inbox) {
  auto driver = exo_driver(exo);
  auto sink = [&inbox](const core::ExoSample& s) {
    std::lock_guard lock(inbox.mu);
    inbox.exo.push_back(s);
  };
  while (!g_stop.load()) driver->poll_once(sink);
  driver->close();
}

}  // namespace

struct LiveDevices::State {
  Inbox inbox;
  std::thread glove, exo;
};

std::string ExoInput::name() const {
  if (!can_interface.empty()) return "--exo-can " + can_interface;
  if (!can_replay.empty()) return "--exo-can-replay " + can_replay;
  return "--exo-port " + serial_port;
}

core::Status check_exo_input(const ExoInput& exo) {
  if (!exo.can_interface.empty()) {
    if (auto t = tp::SocketCanTransport::open(exo.can_interface); !t) return core::make_error(exo.name() + ": " +
                                                                                              t.error().message);
  }
  if (!exo.can_replay.empty()) {
    if (auto log = tp::load_candump(exo.can_replay); !log) return core::make_error(exo.name() + ": " +
                                                                                   log.error().message);
  }
  return core::ok_status();
}

LiveDevices::LiveDevices(std::string glove_port, std::string exo_port)
    : LiveDevices(std::move(glove_port), ExoInput{std::move(exo_port), {}, {}, {}, 120}) {}

LiveDevices::LiveDevices(std::string glove_port, ExoInput exo) : state_(std::make_unique<State>()) {
  g_stop.store(false);
  cyberglove_cli::install_stop_signals();
  state_->glove = std::thread(glove_thread, std::move(glove_port), std::ref(state_->inbox));
  state_->exo = std::thread(exo_thread, std::move(exo), std::ref(state_->inbox));
}

LiveDevices::~LiveDevices() { stop(); }

void LiveDevices::take(std::vector<core::GloveSample>& glove, std::vector<core::ExoSample>& exo) {
  std::lock_guard lock(state_->inbox.mu);
  glove.insert(glove.end(), state_->inbox.glove.begin(), state_->inbox.glove.end());
  exo.insert(exo.end(), state_->inbox.exo.begin(), state_->inbox.exo.end());
  state_->inbox.glove.clear();
  state_->inbox.exo.clear();
}

bool LiveDevices::stopping() const { return g_stop.load(); }

void LiveDevices::stop() {
  g_stop.store(true);
  if (state_->glove.joinable()) state_->glove.join();
  if (state_->exo.joinable()) state_->exo.join();
}

std::string LiveDevices::error() const {
  std::lock_guard lock(state_->inbox.mu);
  return state_->inbox.error;
}

int run_fuse_live(fusion::Fuser& fuser, const LiveFuseArgs& args, const FramePrinter& print) {
  LiveDevices devices(args.glove_port, args.exo);
  const Nanos end = args.seconds > 0 ? core::monotonic_now_ns() + static_cast<Nanos>(args.seconds * 1e9) : INT64_MAX;
  std::vector<core::GloveSample> gs;
  std::vector<core::ExoSample> es;
  std::vector<fusion::FusedFrame> frames;
  while (!devices.stopping() && core::monotonic_now_ns() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    devices.take(gs, es);
    // Arrival order across both streams.
    std::size_t i = 0, j = 0;
    while (i < gs.size() || j < es.size()) {
      if (j >= es.size() || (i < gs.size() && gs[i].host_ns <= es[j].host_ns)) {
        fuser.add_glove(gs[i++]);
      } else {
        fuser.add_exo(es[j++]);
      }
    }
    gs.clear();
    es.clear();
    fuser.poll(core::monotonic_now_ns(), frames);
    for (const fusion::FusedFrame& f : frames) print(f);
    frames.clear();
    std::fflush(stdout);
  }
  devices.stop();
  fuser.flush(frames);
  for (const fusion::FusedFrame& f : frames) print(f);
  std::fflush(stdout);
  if (const std::string e = devices.error(); !e.empty()) {
    std::cerr << "graspctl fuse: " << e << "\n";
    return 1;
  }
  return 0;
}

}  // namespace graspd::tools
