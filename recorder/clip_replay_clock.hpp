// Clip replay's device→host clock fits, started as warm as the recorder's were. The recorder fused a whole session
// in one Fuser, so when a take began each device's clock fit (fusion/clock.hpp) had already seen that device's
// earlier samples; a replay of the take alone started its fits cold, at the take's first arrivals, and on a loaded
// host (a reader that stalled as the take began, its first records arriving late in a burst) mapped the first
// frames further from the recorded t_ns than the 4 ms tolerance (the test ATakeRecordedUnderLoadReplaysWith-
// TheRecordedFrameTimes makes such a take). The clip does not store the recorder's fit, but it holds what the fit
// was made of: the device's arrival times. So a replay first fits a line to the take's own samples (the first clock
// segment: up to a device reset), with the fusion clock's own algorithm run from the segment's end back to its start
// (weighted toward the start, where the take began), and feeds the Fuser's fits prior observations on that line
// before the take's samples; as many as the recorder's fit had, by what the clip says (warmth_of). Pure.
// (clip_replay.cpp feeds them: the glove's through the Fuser, whose frames of them are dropped; the exoskeleton's
// to a clock of its own that maps the take's frames for the Fuser, so that no prior arm state enters its history.)
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "core/samples.hpp"
#include "core/time.hpp"
#include "fusion/clock.hpp"
#include "recorder/clip_replay_walk.hpp"

namespace graspd::recorder {

// Prior observations for a fit that had been running long: forgetting 0.998 leaves 0.998^2000 ≈ 2 % of the first
// one's weight, so 2000 make the weights of a fit that ran for hours.
inline constexpr std::size_t kWarmPriorObservations = 2000;

struct ClockObservation {
  core::Nanos device_ns = 0;
  core::Nanos host_ns = 0;  // arrival
};

// How one device's replay fit was started.
struct ClockWarmup {
  std::size_t prior_observations = 0;    // fed before the take's first sample (0: cold, as the recorder's was)
  std::size_t segment_observations = 0;  // the take's observations the prior line was fitted to
  std::string why;                       // what the clip says about the recorder's fit there
};

// How a replay's two clock fits were started.
struct ReplayClocks {
  ClockWarmup glove, exo;
};

// The line of the first clock segment of `observations` (arrival order, not empty): the fusion clock's fit run from
// the segment's end back to its first observation, so that it weighs the take's start most.
class SegmentLine {
 public:
  SegmentLine(std::span<const ClockObservation> observations, const fusion::ClockOptions& options);
  core::Nanos host_at(core::Nanos device_ns) const;  // the line, extrapolated before the segment as well
  std::size_t segment_observations() const { return segment_; }
  // `count` observations on the line, one `period_ns` apart (device time), the last one a period before
  // `first_device_ns`: the samples the device sent before it, without their arrival jitter.
  std::vector<ClockObservation> priors(core::Nanos first_device_ns, std::size_t count, core::Nanos period_ns) const;

 private:
  fusion::DeviceClock reverse_;  // fitted to (−device, −host)
  std::size_t segment_ = 0;
};

// The median device-time step of the observations (0 when fewer than two).
core::Nanos median_period_ns(std::span<const ClockObservation> observations);

// Where the take's first sample of `device` is: its arrival, and the host time the line puts it at.
struct FirstSample {
  core::Nanos arrival_ns = 0;
  core::Nanos line_ns = 0;
};

// How many prior observations the recorder's fit of `device` had at its first sample in the take:
// - none when the device was (re)opened inside the take before that sample (the take's own host→device exchange,
//   or a DEVICE_BACK event, came first): the recorder's fit started there too, the device's clock being taken to
//   restart when it is opened;
// - when the take's copied start-up exchange (ClipHeader.startup) says when the device went live, the samples the
//   device sent between then and the first one: the line's period steps back from the first sample, the earliest
//   one period after going live (the device answers the stream command with its first record a period later, as
//   the emulator does), at most kWarmPriorObservations;
// - else kWarmPriorObservations: the device streamed before the take (as in `sim dataset`'s sessions, which fuse a
//   warm-up trial first).
// `why` says which.
ClockWarmup warmth_of(const ClipContents& clip, v1::ClipDevice device, FirstSample first, core::Nanos period_ns);

}  // namespace graspd::recorder
