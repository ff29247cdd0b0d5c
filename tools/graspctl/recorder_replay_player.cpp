// Playing one recorded device on a pty master for `clip replay --serve` (see recorder_replay_player.hpp).
#include "tools/graspctl/recorder_replay_player.hpp"

#include <algorithm>
#include <array>
#include <thread>

#include "drivers/transport/replay_peer.hpp"

namespace graspd::tools::clip_replay {
namespace {

namespace cg = drivers::cyberglove;
namespace tp = drivers::transport;
using core::Nanos;

constexpr Nanos kSlice = 10 * core::kNsPerMs;  // longest wait between looks at the stop flag and the driver

Nanos now_ns() { return core::monotonic_now_ns(); }

void open_timeline(Timeline& tl) {
  Nanos zero = 0;
  tl.start_ns.compare_exchange_strong(zero, now_ns());
}

bool wait_timeline(const Timeline& tl, const std::atomic<bool>& stop) {
  while (tl.start_ns.load() == 0) {
    if (stop.load()) return false;
    std::this_thread::sleep_for(std::chrono::nanoseconds(kSlice / 5));
  }
  return true;
}

void write_out(tp::PtyPair& pty, std::vector<std::uint8_t>& out, PlayerStats& st) {
  if (out.empty()) return;
  if (pty.write_all(out).status == tp::IoStatus::ok) ++st.replies;
  out.clear();
}

// Reads what the driver sent within timeout_ns and lets the emulator answer it (Ctrl-R's late reply included).
void serve_commands(tp::PtyPair& pty, cg::GloveEmulator& emu, Nanos timeout_ns, PlayerStats& st) {
  std::array<std::uint8_t, 256> buf{};
  std::vector<std::uint8_t> out;
  const tp::IoResult r = pty.read_some(buf, std::max<Nanos>(timeout_ns, 0));
  if (r.status == tp::IoStatus::ok) emu.receive(std::span(buf.data(), r.bytes), now_ns(), out);
  if (!emu.streaming()) emu.advance(now_ns(), out);  // the Ctrl-R reply; never records (those are recorded)
  write_out(pty, out, st);
}

bool emulated_handshake(tp::PtyPair& pty, cg::GloveEmulator& emu, PlayerStats& st, const std::atomic<bool>& stop) {
  while (!emu.streaming()) {
    if (stop.load()) return false;
    serve_commands(pty, emu, kSlice, st);
  }
  return true;
}

// False only when stopped.
bool recorded_handshake(tp::PtyPair& pty, const PlayerSpec& spec, PlayerStats& st, const std::atomic<bool>& stop) {
  tp::ReplayPeerOptions o;
  o.expect_timeout_ns = spec.reply_timeout_ns;
  o.close_at_end = false;
  tp::ReplayPeer peer(pty, *spec.recorded_handshake, o);
  std::atomic<bool> done{false};
  std::thread watch([&] {
    while (!done.load()) {
      if (stop.load()) peer.request_stop();
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });
  const tp::ReplayReport report = peer.run();
  done.store(true);
  watch.join();
  st.replies = report.writes_matched;
  if (report.stopped) return false;
  // A driver that starts up differently is told about, and the stream is played all the same.
  if (!report.ok()) st.problem = spec.device + ": the driver's start-up differs from the recording:\n" + report.summary();
  return true;
}

// Waits until due_ns (answering the driver meanwhile when there is an emulator); false when stopped.
bool wait_until(Nanos due_ns, tp::PtyPair& pty, cg::GloveEmulator* emu, PlayerStats& st,
                const std::atomic<bool>& stop) {
  for (Nanos now = now_ns(); now < due_ns; now = now_ns()) {
    if (stop.load()) return false;
    const Nanos wait = std::min(due_ns - now, kSlice);
    if (emu) serve_commands(pty, *emu, wait, st);
    else std::this_thread::sleep_for(std::chrono::nanoseconds(wait));
  }
  return !stop.load();
}

}  // namespace

PlayerStats play_device(tp::PtyPair& pty, const PlayerSpec& spec, Timeline& tl, const std::atomic<bool>& stop) {
  PlayerStats st;
  std::optional<cg::GloveEmulator> emu;
  if (spec.recorded_handshake) {
    st.handshake = "recorded";
    if (!recorded_handshake(pty, spec, st, stop)) return st;
    open_timeline(tl);
  } else if (spec.emulated_handshake) {
    st.handshake = "emulated";
    emu.emplace(*spec.emulated_handshake, now_ns());
    if (!emulated_handshake(pty, *emu, st, stop)) return st;
    open_timeline(tl);
  }
  if (!wait_timeline(tl, stop)) return st;
  for (std::uint64_t pass = 0;; ++pass) {
    const Nanos shift = static_cast<Nanos>(pass) * tl.length_ns;
    for (const TimedChunk& c : spec.stream) {
      const Nanos due = tl.start_ns.load() + static_cast<Nanos>(static_cast<double>(c.host_ns - tl.origin_ns + shift) / tl.speed);
      if (!wait_until(due, pty, emu ? &*emu : nullptr, st, stop)) return st;
      const tp::IoResult w = pty.write_all(c.bytes);
      if (w.status != tp::IoStatus::ok) {
        ++st.dropped_chunks;
        continue;
      }
      st.max_late_ns = std::max(st.max_late_ns, now_ns() - due);
      ++st.chunks;
      st.bytes += c.bytes.size();
    }
    ++st.passes;
    if (!tl.loop || stop.load()) break;
  }
  pty.close_when_drained(core::kNsPerSec);
  return st;
}

}  // namespace graspd::tools::clip_replay
