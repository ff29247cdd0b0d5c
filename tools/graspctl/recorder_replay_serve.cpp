// `graspctl clip replay --serve`: one pty per recorded device, paths printed as `graspctl emulate subject` prints
// them, the recorded device bytes played to whatever driver opens them (recorder_replay_player.cpp).
#include "tools/graspctl/recorder_replay_serve.hpp"

#include <algorithm>
#include <atomic>
#include <csignal>
#include <iostream>
#include <memory>
#include <thread>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "recorder/clip_reader.hpp"
#include "recorder/clip_replay_devices.hpp"
#include "tools/graspctl/recorder_replay_player.hpp"

namespace graspd::tools::clip_replay {
namespace {

namespace cg = drivers::cyberglove;
namespace tp = drivers::transport;
namespace rec = graspd::recorder;
using core::Nanos;

std::atomic<bool> g_serve_stop{false};

void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = [](int) { g_serve_stop.store(true); };
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

const v1::ClipDeviceInfo* info_of(const rec::ClipContents& clip, v1::ClipDevice device) {
  for (const v1::ClipDeviceInfo& d : clip.header->devices()) {
    if (d.device() == device) return &d;
  }
  return nullptr;
}

int option(const v1::ClipDeviceInfo* info, const char* key, int fallback) {
  if (!info) return fallback;
  const auto it = info->options().find(key);
  if (it == info->options().end()) return fallback;
  try {
    return std::stoi(it->second);
  } catch (const std::exception&) {
    return fallback;
  }
}

// The emulator configured as the recorded glove: its sensors, hand and hires mode from the clip header.
cg::EmulatorConfig emulator_config(const rec::ClipContents& clip) {
  const v1::ClipDeviceInfo* info = info_of(clip, v1::CLIP_DEVICE_CYBERGLOVE);
  cg::EmulatorConfig c;
  const int reported = option(info, "sensors", clip.header->calibration().glove_sensors());
  c.sensors = reported > 18 ? 22 : 18;
  c.hires = option(info, "hires", 0) != 0;
  c.right_hand = clip.header->calibration().hand() != "left";
  return c;
}

// The device's start-up exchange as a script for the recorded handshake: its chunks, both directions, spaced as
// recorded.
tp::Capture handshake_script(const std::vector<const v1::RawChunk*>& chunks) {
  tp::Capture hs;
  const Nanos t0 = chunks.empty() ? 0 : chunks.front()->host_ns();
  for (std::size_t i = 0; i < chunks.size(); ++i) {
    tp::CaptureChunk c;
    c.t_ns = std::max<Nanos>(0, chunks[i]->host_ns() - t0);
    c.dir = chunks[i]->direction() == v1::RAW_DIRECTION_TO_DEVICE ? tp::Direction::to_device : tp::Direction::from_device;
    c.bytes.assign(chunks[i]->data().begin(), chunks[i]->data().end());
    c.line = static_cast<int>(i + 1);
    hs.chunks.push_back(std::move(c));
  }
  return hs;
}

// The header says the device's start-up exchange was cut at the recorder's cap (then it is not used).
bool startup_truncated(const rec::ClipContents& clip, v1::ClipDevice device) {
  return std::any_of(clip.header->startup().begin(), clip.header->startup().end(), [&](const v1::ClipStartup& s) {
    return s.device() == device && s.dropped_chunks() > 0;
  });
}

// Splits a device's chunks into the start-up the player answers the driver with and the stream it plays. First
// choice: the start-up exchange the take carries (RawChunk.startup), and then every device→host chunk of the
// take is stream. A clip without one (older clips, `sim dataset`), or whose exchange was cut short: the take's
// chunks up to its last host→device chunk are the start-up, the rest the stream; and a glove with no
// host→device chunk at all is answered by the emulator.
PlayerSpec make_spec(const rec::ClipContents& clip, v1::ClipDevice device, Nanos reply_timeout_ns) {
  PlayerSpec spec;
  spec.device = std::string(rec::device_name(device));
  spec.reply_timeout_ns = reply_timeout_ns;
  std::vector<const v1::RawChunk*> startup, mine;
  for (const rec::OffsetRaw& o : clip.raw) {
    if (o.raw.device() != device || o.raw.data().empty()) continue;
    (o.raw.startup() ? startup : mine).push_back(&o.raw);
  }
  const bool marked = !startup.empty() && !startup_truncated(clip, device) &&
                      std::any_of(startup.begin(), startup.end(), [](const v1::RawChunk* r) {
                        return r->direction() == v1::RAW_DIRECTION_TO_DEVICE;
                      });
  std::size_t stream_from = 0;
  if (marked) {
    spec.recorded_handshake = handshake_script(startup);
    spec.handshake_source = "the take's start-up copy";
  } else {
    for (std::size_t i = 0; i < mine.size(); ++i) {
      if (mine[i]->direction() == v1::RAW_DIRECTION_TO_DEVICE) stream_from = i + 1;
    }
    if (stream_from > 0) {
      spec.recorded_handshake = handshake_script({mine.begin(), mine.begin() + static_cast<std::ptrdiff_t>(stream_from)});
      spec.handshake_source = "the take's own commands";
    } else if (device == v1::CLIP_DEVICE_CYBERGLOVE) {
      spec.emulated_handshake = emulator_config(clip);
    }
  }
  for (std::size_t i = stream_from; i < mine.size(); ++i) {
    if (mine[i]->direction() == v1::RAW_DIRECTION_TO_DEVICE) continue;
    spec.stream.push_back({mine[i]->host_ns(), {mine[i]->data().begin(), mine[i]->data().end()}});
  }
  return spec;
}

void set_timeline(const std::vector<PlayerSpec>& specs, const ServeArgs& a, Timeline& tl) {
  Nanos first = INT64_MAX, last = INT64_MIN;
  for (const PlayerSpec& s : specs) {
    if (s.stream.empty()) continue;
    first = std::min(first, s.stream.front().host_ns);
    last = std::max(last, s.stream.back().host_ns);
  }
  tl.origin_ns = first == INT64_MAX ? 0 : first;
  tl.length_ns = first == INT64_MAX ? 0 : last - first + 10 * core::kNsPerMs;
  tl.speed = a.speed;
  tl.loop = a.loop;
}

void print_paths(const std::vector<PlayerSpec>& specs, const std::vector<std::unique_ptr<tp::PtyPair>>& ptys,
                 bool json) {
  nlohmann::json j = nlohmann::json::object();
  std::string text;
  for (std::size_t i = 0; i < specs.size(); ++i) {
    const std::string role = specs[i].device == "cyberglove" ? "glove" : "exo";
    j[role] = ptys[i]->slave_path();
    text += role + " " + ptys[i]->slave_path() + "\n";
  }
  std::cout << (json ? j.dump() + "\n" : text) << std::flush;
}

void print_totals(const std::vector<PlayerSpec>& specs, const std::vector<PlayerStats>& stats) {
  for (std::size_t i = 0; i < specs.size(); ++i) {
    const PlayerStats& s = stats[i];
    std::cerr << fmt::format("clip replay --serve: {}: {} of {} chunks ({} bytes) in {} passes, {} dropped (nobody "
                             "reading), at most {:.1f} ms late{}\n",
                             specs[i].device, s.chunks, specs[i].stream.size() * std::max<std::uint64_t>(s.passes, 1),
                             s.bytes, s.passes, s.dropped_chunks, static_cast<double>(s.max_late_ns) / 1e6,
                             s.handshake.empty() ? ""
                             : ", start-up " + s.handshake +
                                   (specs[i].handshake_source.empty() ? "" : " (" + specs[i].handshake_source + ")"));
    if (!s.problem.empty()) std::cerr << "clip replay --serve: " << s.problem << "\n";
  }
}

}  // namespace

int serve_clip(const ServeArgs& a, const rec::ClipContents& clip) {
  std::vector<PlayerSpec> specs;
  const Nanos reply_timeout = static_cast<Nanos>(a.reply_timeout_s * 1e9);
  for (const v1::ClipDevice d : {v1::CLIP_DEVICE_CYBERGLOVE, v1::CLIP_DEVICE_GYPSY}) {
    PlayerSpec s = make_spec(clip, d, reply_timeout);
    if (s.stream.empty() && !s.recorded_handshake) {
      std::cerr << "clip replay --serve: " << a.file << ": no raw chunks for " << s.device << ": not served\n";
      continue;
    }
    specs.push_back(std::move(s));
  }
  if (specs.empty()) {
    std::cerr << "graspctl clip replay: " << a.file << ": no raw chunks for any device: nothing to serve\n";
    return 1;
  }
  std::vector<std::unique_ptr<tp::PtyPair>> ptys;
  for (const PlayerSpec& s : specs) {
    auto pty = tp::PtyPair::open();
    if (!pty) {
      std::cerr << "graspctl clip replay: --serve: " << s.device << ": " << pty.error().message << "\n";
      return 1;
    }
    (*pty)->set_write_timeout_ns(50 * core::kNsPerMs);  // nobody reading: drop the chunk, keep the timeline
    ptys.push_back(std::move(pty.value()));
  }
  Timeline tl;
  set_timeline(specs, a, tl);
  const bool gated = std::any_of(specs.begin(), specs.end(), [](const PlayerSpec& s) {
    return s.recorded_handshake || s.emulated_handshake;
  });
  install_stop_handlers();  // before the paths go out: whoever reads them may stop us at once
  print_paths(specs, ptys, a.json);
  if (!gated) tl.start_ns.store(core::monotonic_now_ns());
  std::vector<PlayerStats> stats(specs.size());
  std::vector<std::thread> threads;
  for (std::size_t i = 0; i < specs.size(); ++i) {
    threads.emplace_back([&, i] { stats[i] = play_device(*ptys[i], specs[i], tl, g_serve_stop); });
  }
  for (std::thread& t : threads) t.join();
  print_totals(specs, stats);
  return 0;
}

}  // namespace graspd::tools::clip_replay
