// graspctl fuse --glove-port P --exo-port Q | --exo-can IFACE | --exo-can-replay CANDUMP: both devices run by
// the capture library's device manager feeding one Fuser; frames are printed as they become ready. Stops on
// Ctrl-C / SIGTERM or after --seconds.
#include "tools/graspctl/cmd_fusion_live.hpp"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <iostream>
#include <mutex>
#include <thread>

#include "capture/device_manager.hpp"
#include "drivers/transport/can.hpp"
#include "drivers/transport/candump.hpp"
#include "tools/graspctl/cyberglove_live.hpp"

namespace graspd::tools {
namespace {

namespace tp = drivers::transport;
namespace v1 = graspd::v1;
using core::Nanos;

// Ctrl-C / SIGTERM, and stop().
std::atomic<bool>& g_stop = cyberglove_cli::stop_requested();

// A candump log played at its own pace from the first open on (host times: now + the log's offsets); reopening
// after its end fails (the device manager retries) instead of starting it over.
capture::CanTransportFactory replay_factory(const std::string& path) {
  auto opened = std::make_shared<bool>(false);
  return [path, opened](const capture::DeviceConfig&) -> core::Result<std::unique_ptr<tp::CanTransport>> {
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

// The two devices as the capture library's device manager runs them.
std::vector<capture::DeviceConfig> device_configs(const std::string& glove_port, const ExoInput& exo) {
  std::vector<capture::DeviceConfig> configs(2);
  configs[0].name = "glove";
  configs[0].kind = "cyberglove";
  configs[0].path = glove_port;
  capture::DeviceConfig& e = configs[1];
  e.name = "exo";
  e.kind = "gypsy";
  e.exo_rate_hz = exo.rate_hz;
  if (exo.serial_port.empty()) {
    e.transport = "can";
    e.can_interface = exo.can_interface.empty() ? exo.can_replay : exo.can_interface;
    e.can_base_id = exo.can.base_id;
    e.can_channels = static_cast<std::uint32_t>(std::max(exo.can.channels, 1));
    // Only the frame set's ids (docs/device-gypsy.md "CAN frame set"): the sync at base, the groups of its
    // channels after it.
    const auto groups = (e.can_channels + 3) / 4;
    for (std::uint32_t id = e.can_base_id; id <= e.can_base_id + groups; ++id) e.can_filters.push_back({id, 0x7FF, false});
  } else {
    e.path = exo.serial_port;
  }
  return configs;
}

}  // namespace

struct DeviceSamples::State {
  mutable std::mutex mu;
  std::vector<core::GloveSample> glove;
  std::vector<core::ExoSample> exo;
  std::string error;  // a device whose first open failed
  std::unique_ptr<capture::DeviceManager> manager;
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

DeviceSamples::DeviceSamples(std::string glove_port, std::string exo_port)
    : DeviceSamples(std::move(glove_port), ExoInput{std::move(exo_port), {}, {}, {}, 120}) {}

DeviceSamples::DeviceSamples(std::string glove_port, ExoInput exo) : state_(std::make_unique<State>()) {
  g_stop.store(false);
  cyberglove_cli::install_stop_signals();
  State* st = state_.get();
  capture::DeviceCallbacks cb;
  cb.on_glove = [st](const core::GloveSample& s) {
    std::lock_guard lock(st->mu);
    st->glove.push_back(s);
  };
  cb.on_exo = [st](const core::ExoSample& s) {
    std::lock_guard lock(st->mu);
    st->exo.push_back(s);
  };
  // A port that never opens ends the run, naming it; a device lost later is reopened by the device manager.
  cb.on_status = [st, glove_port, exo](const v1::DeviceStatus& s) {
    if (s.state() != v1::DEVICE_STATE_OFFLINE || s.message().empty()) return;
    std::lock_guard lock(st->mu);
    if (st->error.empty()) st->error = (s.kind() == "cyberglove" ? "--glove-port " + glove_port : exo.name()) + ": " + s.message();
    g_stop.store(true);
  };
  capture::DeviceManagerOptions o;
  if (!exo.can_replay.empty()) o.can_factory = replay_factory(exo.can_replay);
  st->manager = std::make_unique<capture::DeviceManager>(device_configs(glove_port, exo), std::move(cb), std::move(o));
  if (auto started = st->manager->start(); !started) {
    st->error = started.error().message;
    g_stop.store(true);
  }
}

DeviceSamples::~DeviceSamples() { stop(); }

void DeviceSamples::take(std::vector<core::GloveSample>& glove, std::vector<core::ExoSample>& exo) {
  std::lock_guard lock(state_->mu);
  glove.insert(glove.end(), state_->glove.begin(), state_->glove.end());
  exo.insert(exo.end(), state_->exo.begin(), state_->exo.end());
  state_->glove.clear();
  state_->exo.clear();
}

bool DeviceSamples::stopping() const { return g_stop.load(); }

void DeviceSamples::stop() {
  g_stop.store(true);
  if (state_->manager) state_->manager->stop();
}

std::string DeviceSamples::error() const {
  std::lock_guard lock(state_->mu);
  return state_->error;
}

int run_fuse_live(fusion::Fuser& fuser, const LiveFuseArgs& args, const FramePrinter& print) {
  DeviceSamples devices(args.glove_port, args.exo);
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
