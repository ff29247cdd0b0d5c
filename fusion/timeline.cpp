// One timeline for captures and candump logs (see timeline.hpp).
#include "fusion/timeline.hpp"

#include <cstdio>

namespace graspd::fusion {

CandumpAlignment align_candump(const CaptureStart& glove, core::Nanos first_glove_host_ns,
                               core::Nanos first_candump_ns) {
  CandumpAlignment a;
  if (!is_wall_clock(first_candump_ns)) {
    a.how = "candump times are host monotonic time: used as they are";
    return a;
  }
  if (glove.start_realtime_ns) {
    a.shift_ns = glove.host_start_ns - *glove.start_realtime_ns;
    a.how = "candump wall-clock times moved onto the glove capture's host clock through its start_realtime_ns";
    return a;
  }
  a.shift_ns = first_glove_host_ns - first_candump_ns;
  a.guessed = true;
  a.how = "candump times are wall clock but the glove capture has no '# start_realtime_ns:' header: aligned the "
          "first candump frame with the first glove record (their true offset is unknown)";
  return a;
}

bool reaches(const TimeRange& a, const TimeRange& b, core::Nanos slack_ns) {
  return b.last_ns + slack_ns >= a.first_ns && b.first_ns - slack_ns <= a.last_ns;
}

std::string range_text(const TimeRange& r) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3f..%.3f s", static_cast<double>(r.first_ns) / 1e9,
                static_cast<double>(r.last_ns) / 1e9);
  return buf;
}

}  // namespace graspd::fusion
