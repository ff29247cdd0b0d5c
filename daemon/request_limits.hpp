// What graspd accepts in a request (capture/request_limits.hpp), under the daemon's namespace for the server.
#pragma once

#include "capture/request_limits.hpp"

namespace graspd::daemon {

using capture::find_control_character;
using capture::fit_to_frame_cap;
using capture::kMaxIdBytes;
using capture::kMaxNameBytes;
using capture::kMaxNoteBytes;
using capture::kMaxPathBytes;
using capture::kMaxSessionAngles;
using capture::kMaxSessionTrials;
using capture::kMaxSubscribeStreams;
using capture::kMaxTokenBytes;
using capture::request_problem;

}  // namespace graspd::daemon
