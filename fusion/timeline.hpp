// One timeline for the files `graspctl fuse` reads. Captures carry host CLOCK_MONOTONIC time (`# host_start_ns:`
// plus each chunk's seconds from the capture's start) and, when `graspctl capture` wrote them, the wall clock at
// the same instant (`# start_realtime_ns:`); candump logs carry wall-clock (epoch) seconds from `candump -l`, or
// host monotonic time when graspd's own emulator wrote them. Fusion runs on the glove capture's monotonic clock:
// a wall-clock candump is moved onto it through start_realtime_ns, or — when the capture has no such key — by
// putting its first frame at the glove's first record, with a warning (the offset between the two starts is then
// unknown).
#pragma once

#include <optional>
#include <string>

#include "core/time.hpp"

namespace graspd::fusion {

// Times from this on (2001-09-09 in epoch ns; about 31 years of uptime on the monotonic clock) are wall clock.
inline constexpr core::Nanos kWallClockMinNs = 1'000'000'000'000'000'000LL;

inline bool is_wall_clock(core::Nanos t_ns) { return t_ns >= kWallClockMinNs; }

// The glove capture's clocks at its start.
struct CaptureStart {
  core::Nanos host_start_ns = 0;                 // `# host_start_ns:` (monotonic)
  std::optional<core::Nanos> start_realtime_ns;  // `# start_realtime_ns:` (wall clock at host_start_ns)
};

struct CandumpAlignment {
  core::Nanos shift_ns = 0;  // add to a candump time to get the glove capture's host time
  bool guessed = false;      // first records aligned: the true offset is unknown
  std::string how;           // one line for the operator
};

// How a candump log whose first frame is at first_candump_ns lines up with a glove capture whose first record
// arrived at first_glove_host_ns (host monotonic).
CandumpAlignment align_candump(const CaptureStart& glove, core::Nanos first_glove_host_ns,
                               core::Nanos first_candump_ns);

// The first and last host times of one stream's samples.
struct TimeRange {
  core::Nanos first_ns = 0;
  core::Nanos last_ns = 0;
};

// Whether some time of b lies within slack_ns of a's range (b's samples can reach a's times).
bool reaches(const TimeRange& a, const TimeRange& b, core::Nanos slack_ns);

// "12.345..14.000 s" for an operator's message (seconds on the shared host clock).
std::string range_text(const TimeRange& r);

}  // namespace graspd::fusion
