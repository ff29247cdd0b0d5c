// The load tool's glove and exoskeleton (see load_devices.hpp).
#include "load_devices.hpp"

#include <poll.h>

#include <algorithm>
#include <stdexcept>

#include "drivers/cyberglove/emulator.hpp"
#include "drivers/gypsy/codec.hpp"
#include "drivers/gypsy/emulator.hpp"

namespace graspd::bench {

namespace tp = drivers::transport;
using core::Nanos;

LoadDevices::LoadDevices(std::unique_ptr<LoadMotion> motion) : motion_(std::move(motion)) {
  auto g = tp::PtyPair::open();
  auto e = tp::PtyPair::open();
  if (!g || !e) throw std::runtime_error("pty: " + (g ? e.error().message : g.error().message));
  glove_ = std::move(*g);
  exo_ = std::move(*e);
  glove_->set_write_timeout_ns(5 * core::kNsPerMs);
  exo_->set_write_timeout_ns(5 * core::kNsPerMs);
  record_written_ns_.reserve(1 << 20);
}

LoadDevices::~LoadDevices() { stop(); }

void LoadDevices::start() {
  stop_.store(false);
  thread_ = std::thread([this] { run(); });
}

void LoadDevices::stop() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
}

Nanos LoadDevices::record_written_before(Nanos t_ns) const {
  std::lock_guard lock(mutex_);
  auto it = std::upper_bound(record_written_ns_.begin(), record_written_ns_.end(), t_ns);
  return it == record_written_ns_.begin() ? 0 : *(it - 1);
}

std::uint64_t LoadDevices::glove_records() const {
  std::lock_guard lock(mutex_);
  return record_written_ns_.size();
}

// The glove's records due by now. The synthetic motion leaves the emulator's values; the simulated subject's
// hand is written into each record at the session time it is due (one record at a time, as sim::SimRig does).
std::size_t LoadDevices::emit_glove(drivers::cyberglove::GloveEmulator& glove, Nanos t0, Nanos now,
                                    std::vector<std::uint8_t>& out) {
  const std::uint64_t before = glove.records_sent();
  if (!motion_->sets_hand()) {
    glove.advance(now, out);
    return glove.records_sent() - before;
  }
  std::vector<std::uint8_t> chunk;
  for (int i = 0; i < 64 && glove.next_due_ns() <= now; ++i) {  // bounded: a late loop catches up over calls
    const Nanos due = glove.next_due_ns();
    const std::uint64_t n = glove.records_sent();
    chunk.clear();
    glove.advance(due, chunk);
    if (glove.records_sent() != n && !motion_->set_hand(chunk, glove.format(), due - t0)) ++hand_failures_;
    out.insert(out.end(), chunk.begin(), chunk.end());
  }
  return glove.records_sent() - before;
}

// One loop for both devices: answer the host's glove commands, emit what is due, sleep until the next due time
// or host input (poll), bounded at 2 ms.
void LoadDevices::run() {
  const Nanos t0 = core::monotonic_now_ns();  // session time 0 of the motion
  drivers::cyberglove::GloveEmulator glove(motion_->glove_config(), t0);
  drivers::gypsy::FrameGenerator exo(motion_->exo_config(), motion_->exo_source());
  std::vector<std::uint8_t> out, in(4096);
  while (!stop_.load()) {
    Nanos now = core::monotonic_now_ns();
    out.clear();
    auto r = glove_->read_some(in, 0);
    if (r.status == tp::IoStatus::ok) glove.receive(std::span(in.data(), r.bytes), now, out);
    const std::size_t records = emit_glove(glove, t0, now, out);
    if (!out.empty()) {
      // Stamped just before write(2): stamped after it, a preemption of this thread between the write and the
      // stamp (common on a loaded host) would date the record after the daemon had already read it.
      const Nanos writing = core::monotonic_now_ns();
      if (records != 0) {
        std::lock_guard lock(mutex_);
        record_written_ns_.push_back(writing);
      }
      (void)glove_->write_all(out);
    }
    while (t0 + exo.time_of(exo.frames_made()) <= now) {
      auto f = exo.next();
      if (!f) break;
      (void)exo_->write_all(drivers::gypsy::encode_serial(*f));
      ++exo_frames_;
    }
    now = core::monotonic_now_ns();
    const Nanos due = std::min(glove.next_due_ns(), t0 + exo.time_of(exo.frames_made()));
    const Nanos wait = std::clamp<Nanos>(due - now, 0, 2 * core::kNsPerMs);
    pollfd p{glove_->native_handle(), POLLIN, 0};
    const timespec ts{static_cast<time_t>(wait / core::kNsPerSec), static_cast<long>(wait % core::kNsPerSec)};
    (void)::ppoll(&p, 1, &ts, nullptr);
  }
}

}  // namespace graspd::bench
