// The simulated subject's two emulators on ptys, on one clock (see rig.hpp).
#include "drivers/sim/rig.hpp"

#include <poll.h>
#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <ctime>
#include <limits>

namespace graspd::drivers::sim {
namespace {
constexpr core::Nanos kNever = std::numeric_limits<core::Nanos>::max();
}

SimRig::SimRig(TrialSequence sequence, RigOptions options, const core::Clock& clock)
    : sequence_(std::move(sequence)), options_(options), clock_(clock),
      poses_(PoseSwitch::State{options.initial_pose.value_or(HeldPose::reach), 0}), glove_rng_(options.seed * 2 + 1),
      exo_rng_(options.seed * 2 + 2) {}

core::Result<std::unique_ptr<SimRig>> SimRig::open(TrialSequence sequence, RigOptions options,
                                                   const core::Clock& clock) {
  std::unique_ptr<SimRig> rig(new SimRig(std::move(sequence), options, clock));
  auto glove = transport::PtyPair::open(clock);
  if (!glove) return core::make_error("sim: glove pty: " + glove.error().message);
  auto exo = transport::PtyPair::open(clock);
  if (!exo) return core::make_error("sim: exoskeleton pty: " + exo.error().message);
  rig->glove_pty_ = std::move(*glove);
  rig->exo_pty_ = std::move(*exo);
  rig->glove_pty_->set_write_timeout_ns(options.write_timeout_ns);
  rig->exo_pty_->set_write_timeout_ns(options.write_timeout_ns);

  const core::Subject& subject = rig->sequence_.subject();
  cyberglove::EmulatorConfig gc;
  gc.sensors = static_cast<int>(subject.glove.sensors);
  gc.right_hand = subject.hand == core::Hand::right;
  gc.rate_hz = options.glove_rate_hz;
  rig->glove_ = std::make_unique<cyberglove::GloveEmulator>(gc, 0);

  gypsy::EmulatorConfig ec;
  ec.channels = static_cast<int>(subject.exo.channels());
  ec.rate_hz = options.exo_rate_hz;
  const PoseSwitch* poses = options.initial_pose ? &rig->poses_ : nullptr;
  rig->exo_source_ = std::make_unique<SessionExoSource>(rig->sequence_, options.exo_clock, false, poses);
  rig->exo_gen_ = std::make_unique<gypsy::FrameGenerator>(ec, *rig->exo_source_);
  return rig;
}

core::Nanos SimRig::draw_jitter(SimRandom& rng) const {
  if (options_.jitter_ns <= 0) return 0;
  return static_cast<core::Nanos>(rng.uniform(-1.0, 1.0) * static_cast<double>(options_.jitter_ns));
}

core::Nanos SimRig::next_glove_emit() const {
  const core::Nanos due = glove_->next_due_ns();
  if (due == kNever) return kNever;
  return session_to_host(options_.glove_clock.true_ns(due)) + glove_jitter_ns_;
}

core::Nanos SimRig::next_exo_emit() const {
  if (exo_ended_) return kNever;
  const core::Nanos device = exo_gen_->time_of(exo_gen_->frames_made());
  return session_to_host(options_.exo_clock.true_ns(device)) + exo_jitter_ns_;
}

void SimRig::write(transport::PtyPair& pty, const std::vector<std::uint8_t>& bytes) {
  if (bytes.empty()) return;
  const transport::IoResult r = pty.write_all(bytes);
  if (r.status != transport::IoStatus::ok) {
    ++stats_.write_failures;
    stats_.last_error = r.message;
  }
}

void SimRig::serve_glove_input() {
  std::array<std::uint8_t, 256> buf{};
  for (;;) {
    const transport::IoResult r = glove_pty_->read_some(buf, 0);
    if (r.status != transport::IoStatus::ok || r.bytes == 0) return;
    const core::Nanos device = options_.glove_clock.device_ns(clock_.now_ns() - t0_ns_.load());
    std::vector<std::uint8_t> out;
    glove_->receive(std::span<const std::uint8_t>(buf.data(), r.bytes), device, out);
    if (!out.empty()) ++stats_.glove_replies;
    write(*glove_pty_, out);
  }
}

void SimRig::emit_glove(core::Nanos now) {
  while (next_glove_emit() <= now) {
    const core::Nanos due = glove_->next_due_ns();
    std::vector<std::uint8_t> out;
    glove_->advance(due, out);
    const std::vector<std::uint16_t> values =
        glove_values_at(sequence_, options_.glove_clock, due, options_.initial_pose ? &poses_ : nullptr);
    if (replace_record_values(out, glove_->format(), values)) ++stats_.glove_records;
    write(*glove_pty_, out);
    glove_jitter_ns_ = draw_jitter(glove_rng_);
  }
}

void SimRig::emit_exo(core::Nanos now) {
  while (next_exo_emit() <= now) {
    const std::optional<gypsy::Frame> frame = exo_gen_->next();
    if (!frame) {
      exo_ended_ = true;
      return;
    }
    write(*exo_pty_, gypsy::encode_serial(*frame));
    ++stats_.exo_frames;
    exo_jitter_ns_ = draw_jitter(exo_rng_);
  }
}

void SimRig::wait_until(core::Nanos host_ns) {
  const core::Nanos left = std::clamp<core::Nanos>(host_ns - clock_.now_ns(), 0, 20 * core::kNsPerMs);
  pollfd p{glove_pty_->native_handle(), POLLIN, 0};
  const timespec ts{static_cast<time_t>(left / core::kNsPerSec), static_cast<long>(left % core::kNsPerSec)};
  ::ppoll(&p, 1, &ts, nullptr);
}

void SimRig::hold(HeldPose pose) {
  poses_.set(pose, started_.load() ? clock_.now_ns() - t0_ns_.load() : 0);
}

bool make_thread_realtime(int priority) {
  sched_param p{};
  p.sched_priority = priority;
  return priority > 0 && ::pthread_setschedparam(::pthread_self(), SCHED_FIFO, &p) == 0;
}

core::Status SimRig::run(const std::atomic<bool>& stop) {
  if (options_.realtime_priority > 0) stats_.realtime = make_thread_realtime(options_.realtime_priority);
  t0_ns_.store(clock_.now_ns());
  started_.store(true);
  while (!stop.load()) {
    serve_glove_input();
    const core::Nanos now = clock_.now_ns();
    emit_glove(now);
    emit_exo(now);
    wait_until(std::min(next_glove_emit(), next_exo_emit()));
  }
  return core::ok_status();
}

}  // namespace graspd::drivers::sim
