// Fusion: one timeline of arm and hand. Each glove sample becomes a FusedFrame at its mapped host time, with the
// exoskeleton's joint angles interpolated at that time from its history (then forward kinematics, so segment
// lengths hold), the hand model attached at the wrist, and the convergence factor. Pure: time is an argument.
//
// Frames wait (up to max_delay_ns of host time) for the exoskeleton history to reach their time, so that the arm
// is interpolated rather than extrapolated; max_delay_ns = 0 fuses at once (lowest latency, usually extrapolated
// by up to one exoskeleton period, flagged). An arm state that cannot be reached within max_extrapolation_ns makes
// the frame stale: its arm and keypoints are absent, never invented; the handshape and cf are still the glove's.
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <optional>
#include <span>
#include <vector>

#include "core/hand_model.hpp"
#include "core/kinematics.hpp"
#include "core/result.hpp"
#include "core/samples.hpp"
#include "core/subject.hpp"
#include "core/time.hpp"
#include "fusion/clock.hpp"
#include "fusion/history.hpp"

namespace graspd::fusion {

enum class WristSource {
  glove,  // the hand hangs from the forearm frame through the glove's wrist pitch and yaw (default)
  exo,    // the hand hangs from the exoskeleton's wrist frame; the glove's wrist sensors are ignored
};

struct FuserOptions {
  HistoryOptions exo_history;             // capacity, max_extrapolation_ns (20 ms), max_gap_ns
  ClockOptions glove_clock;
  ClockOptions exo_clock;
  core::Nanos max_delay_ns = 0;           // host time a glove sample may wait for the arm to catch up
  std::size_t max_pending = 64;           // glove samples waiting at most (the oldest is fused when full)
  WristSource wrist = WristSource::glove;
  core::HandModelOptions hand;
};

struct FusedFrame {
  core::Nanos t_ns = 0;        // the glove sample's time on the host clock (mapped device time)
  core::Nanos arrival_ns = 0;  // the glove sample's host arrival
  bool stale = false;          // no arm state within reach: arm and keypoints are absent
  bool extrapolated = false;   // the arm state was extrapolated (within max_extrapolation_ns)
  core::Vec3 shoulder, elbow, wrist;                      // lab frame, metres (absent when stale)
  std::array<core::Vec3, core::kFingers> fingertips{};    // thumb … pinkie (absent when stale)
  std::array<core::Vec3, core::kPalmPoints> palm{};       // index MCP, pinkie MCP, palm base (absent when stale)
  core::ArmAngles arm;                                    // joint angles at t_ns (absent when stale)
  core::Handshape hand_rad{};                             // 22 angles, 22-sensor order
  double cf = 0.0;                                        // convergence factor: 0 fist, 1 flat
};

// Joint angles are interpolated component-wise (the history's lerp), then forward kinematics places the arm.
struct ArmAnglesLerp {
  core::ArmAngles operator()(const core::ArmAngles& a, const core::ArmAngles& b, double f) const;
};

struct FuserStats {
  std::uint64_t glove_samples = 0;
  std::uint64_t exo_samples = 0;
  std::uint64_t frames = 0;
  std::uint64_t stale_frames = 0;
  std::uint64_t extrapolated_frames = 0;
  std::uint64_t rejected_glove = 0;  // sensor count differs from the subject's glove
  std::uint64_t rejected_exo = 0;    // too few channels for the channel map, or older than the history
};

class Fuser {
 public:
  static core::Result<Fuser> create(const core::Subject& subject, FuserOptions options = {});

  // Feed samples in arrival order. Exoskeleton samples go to the history; glove samples wait for fusion.
  void add_exo(const core::ExoSample& sample);
  void add_glove(const core::GloveSample& sample);
  // Appends the frames that are ready at host time now_ns (glove order) and returns how many.
  std::size_t poll(core::Nanos now_ns, std::vector<FusedFrame>& out);
  // Appends every waiting frame (end of input).
  std::size_t flush(std::vector<FusedFrame>& out);
  // Recorded samples, each stream in arrival order: fed merged by host_ns (an exoskeleton sample first on a tie),
  // polled at each arrival as the live pipeline is, then flushed; the frames are appended to `out`.
  void fuse_recorded(std::span<const core::GloveSample> glove, std::span<const core::ExoSample> exo,
                     std::vector<FusedFrame>& out);

  // The frame for a handshape at host time t_ns against the current history (no clocks, no queue).
  FusedFrame fuse(core::Nanos t_ns, const core::Handshape& hand) const;

  const FuserStats& stats() const { return stats_; }
  const DeviceClock& glove_clock() const { return glove_clock_.device_clock(); }
  const DeviceClock& exo_clock() const { return exo_clock_.device_clock(); }
  const core::HandModel& hand_model() const { return hand_; }

 private:
  Fuser(const core::Subject& subject, FuserOptions options, core::HandModel hand);
  struct Pending {
    core::Nanos t_ns;
    core::Nanos arrival_ns;
    core::Handshape hand;
  };
  void emit(const Pending& p, std::vector<FusedFrame>& out);

  core::Subject subject_;
  FuserOptions options_;
  core::HandModel hand_;
  StreamClock glove_clock_;
  StreamClock exo_clock_;
  History<core::ArmAngles, ArmAnglesLerp> exo_;
  std::deque<Pending> pending_;
  FuserStats stats_;
};

}  // namespace graspd::fusion
