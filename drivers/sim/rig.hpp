// The simulated subject on two ptys: one loop, one host clock, drives the CyberGlove emulator (protocol state
// machine, records rewritten with the subject's hand) and the Gypsy frame generator (the subject's arm), each
// through its own drifting device clock, with arrival jitter. A driver opens glove_path() / exo_path() as
// ordinary serial ports. Ground truth for any instant comes from sequence(). After a pass of a sequence that does
// not loop, the subject rests and both devices keep streaming until stopped.
#pragma once

#include <atomic>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/result.hpp"
#include "core/time.hpp"
#include "drivers/cyberglove/emulator.hpp"
#include "drivers/gypsy/emulator.hpp"
#include "drivers/sim/poses.hpp"
#include "drivers/sim/session.hpp"
#include "drivers/sim/sources.hpp"
#include "drivers/transport/pty.hpp"

namespace graspd::drivers::sim {

struct RigOptions {
  DeviceClockModel glove_clock{-200.0};     // the glove's oscillator, ppm
  DeviceClockModel exo_clock{+200.0};       // the exoskeleton's oscillator, ppm
  core::Nanos jitter_ns = 2 * core::kNsPerMs;  // arrival = sampling instant + uniform(−jitter, +jitter)
  std::uint64_t seed = 1;                   // of the jitter
  int exo_rate_hz = 120;
  double glove_rate_hz = 100.0;             // the glove's power-on period (the driver sets its own)
  core::Nanos write_timeout_ns = 5 * core::kNsPerMs;  // nobody reading: drop the frame rather than stall
  // SCHED_FIFO priority for the thread that calls run() (0 = leave it alone). A device sends on its own
  // oscillator whatever else the host is doing; on a loaded host an ordinary thread wakes late by milliseconds,
  // which would add one-sided (late-only) jitter beyond jitter_ns. Needs root or CAP_SYS_NICE; falls back.
  int realtime_priority = 0;
  // Hold calibration poses on request (SimRig::hold): the subject starts in this pose instead of its trials.
  std::optional<HeldPose> initial_pose;
};

// Gives the calling thread SCHED_FIFO at `priority` (1..99). False (thread unchanged) when not permitted.
bool make_thread_realtime(int priority);

struct RigStats {
  std::uint64_t glove_records = 0;   // data records sent (values from the subject)
  std::uint64_t glove_replies = 0;   // command replies sent
  std::uint64_t exo_frames = 0;
  std::uint64_t write_failures = 0;  // frames dropped because the pty did not take them
  bool realtime = false;             // run() got the SCHED_FIFO priority it asked for
  std::string last_error;
};

class SimRig {
 public:
  static core::Result<std::unique_ptr<SimRig>> open(TrialSequence sequence, RigOptions options = {},
                                                    const core::Clock& clock = core::MonotonicClock::instance());
  const std::string& glove_path() const { return glove_pty_->slave_path(); }
  const std::string& exo_path() const { return exo_pty_->slave_path(); }

  // Streams until `stop` is set (the session's time 0 is the call). Returns why it stopped.
  core::Status run(const std::atomic<bool>& stop);
  // Host time of session time 0 (valid once run() started; see started()).
  core::Nanos t0_ns() const { return t0_ns_.load(); }
  bool started() const { return started_.load(); }
  const TrialSequence& sequence() const { return sequence_; }
  const RigOptions& options() const { return options_; }
  // From now on (the next record or frame) the subject holds `pose` (reach: the trials, from their start).
  // Thread-safe. Without RigOptions::initial_pose the rig ignores it (the trials play as they always did).
  void hold(HeldPose pose);
  PoseSwitch::State held() const { return poses_.get(); }
  // Session time at which the glove sampled the record stamped with this device time (unwrapped ticks in ns).
  core::Nanos glove_sample_time(core::Nanos device_ns) const { return options_.glove_clock.true_ns(device_ns); }
  // Read after run() returns.
  const RigStats& stats() const { return stats_; }

 private:
  SimRig(TrialSequence sequence, RigOptions options, const core::Clock& clock);
  core::Nanos session_to_host(core::Nanos session_ns) const { return t0_ns_.load() + session_ns; }
  core::Nanos next_glove_emit() const;
  core::Nanos next_exo_emit() const;
  void serve_glove_input();
  void emit_glove(core::Nanos now);
  void emit_exo(core::Nanos now);
  void write(transport::PtyPair& pty, const std::vector<std::uint8_t>& bytes);
  void wait_until(core::Nanos host_ns);
  core::Nanos draw_jitter(SimRandom& rng) const;

  TrialSequence sequence_;
  RigOptions options_;
  const core::Clock& clock_;
  std::unique_ptr<transport::PtyPair> glove_pty_, exo_pty_;
  std::unique_ptr<cyberglove::GloveEmulator> glove_;
  std::unique_ptr<SessionExoSource> exo_source_;
  std::unique_ptr<gypsy::FrameGenerator> exo_gen_;
  PoseSwitch poses_;
  SimRandom glove_rng_, exo_rng_;
  core::Nanos glove_jitter_ns_ = 0, exo_jitter_ns_ = 0;
  std::atomic<core::Nanos> t0_ns_{0};
  std::atomic<bool> started_{false};
  bool exo_ended_ = false;
  RigStats stats_;
};

}  // namespace graspd::drivers::sim
