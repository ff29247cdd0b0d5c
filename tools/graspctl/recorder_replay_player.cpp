// Playing one recorded device on a pty master for `clip replay --serve` (see recorder_replay_player.hpp).
#include "tools/graspctl/recorder_replay_player.hpp"

#include <algorithm>
#include <array>
#include <thread>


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

// The recorded start-up, answered by content (a fake device, as gpsd's): every host→device chunk of the recording
// with the device→host chunks that followed it. When what the driver sent starts with the next recorded command,
// its recorded answer is played and the script moves on; a command met earlier in the script (a driver retrying,
// say Ctrl-C, because a loaded host made it miss the settle window) gets that earlier answer again; a byte that
// starts no recorded command is dropped and counted. Done when the last recorded command has been answered.
struct Exchange {
  std::vector<std::uint8_t> command;
  std::vector<std::vector<std::uint8_t>> answer;
};

std::vector<Exchange> exchanges(const tp::Capture& script) {
  std::vector<Exchange> out;
  for (const tp::CaptureChunk& c : script.chunks) {
    if (c.dir == tp::Direction::to_device) out.push_back({c.bytes, {}});
    else if (!out.empty()) out.back().answer.push_back(c.bytes);
  }
  return out;
}

bool starts_with(const std::vector<std::uint8_t>& data, const std::vector<std::uint8_t>& prefix) {
  return data.size() >= prefix.size() && std::equal(prefix.begin(), prefix.end(), data.begin());
}

bool could_become(const std::vector<std::uint8_t>& data, const std::vector<Exchange>& ex) {
  return std::any_of(ex.begin(), ex.end(), [&](const Exchange& e) {
    return data.size() < e.command.size() && std::equal(data.begin(), data.end(), e.command.begin());
  });
}

// One step over the pending driver bytes: true when something was consumed.
bool answer_one(tp::PtyPair& pty, const std::vector<Exchange>& ex, std::size_t& next,
                std::vector<std::uint8_t>& pending, PlayerStats& st, std::uint64_t& unexpected) {
  std::optional<std::size_t> hit;
  if (next < ex.size() && starts_with(pending, ex[next].command)) hit = next;
  for (std::size_t i = 0; !hit && i < next; ++i) {
    if (starts_with(pending, ex[i].command)) hit = i;
  }
  if (hit) {
    for (const auto& a : ex[*hit].answer) pty.write_all(a);
    pending.erase(pending.begin(), pending.begin() + static_cast<std::ptrdiff_t>(ex[*hit].command.size()));
    ++st.replies;
    if (*hit == next) ++next;
    return true;
  }
  if (pending.empty() || could_become(pending, ex)) return false;
  pending.erase(pending.begin());
  ++unexpected;
  return true;
}

// False only when stopped.
bool recorded_handshake(tp::PtyPair& pty, const PlayerSpec& spec, PlayerStats& st, const std::atomic<bool>& stop) {
  const std::vector<Exchange> ex = exchanges(*spec.recorded_handshake);
  std::size_t next = 0;
  std::uint64_t unexpected = 0;
  std::vector<std::uint8_t> pending;
  std::array<std::uint8_t, 256> buf{};
  Nanos last_progress = now_ns();
  while (next < ex.size()) {
    if (stop.load()) return false;
    if (now_ns() - last_progress > spec.reply_timeout_ns) {
      st.problem = spec.device + ": the driver never sent the recorded command " + tp::to_hex(ex[next].command) +
                   " (exchange " + std::to_string(next + 1) + " of " + std::to_string(ex.size()) +
                   "); streaming the recording anyway";
      return true;
    }
    const tp::IoResult r = pty.read_some(buf, kSlice);
    if (r.status == tp::IoStatus::ok) pending.insert(pending.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(r.bytes));
    while (answer_one(pty, ex, next, pending, st, unexpected)) last_progress = now_ns();
  }
  if (unexpected) st.problem = spec.device + ": " + std::to_string(unexpected) + " bytes from the driver matched no recorded command";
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
