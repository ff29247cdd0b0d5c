// `graspctl clip replay --serve`: a clip's recorded devices served on ptys (recorder_replay_serve*.cpp).
#pragma once

#include <string>

#include "recorder/clip_replay_walk.hpp"

namespace graspd::tools::clip_replay {

struct ServeArgs {
  std::string file;
  bool loop = false;
  double speed = 1.0;
  bool json = false;               // the pty paths as one JSON line instead of `glove PATH` / `exo PATH`
  double reply_timeout_s = 5.0;    // recorded handshake: how long to wait for each recorded host→device chunk
};

// Blocks until the recording has played (every loop, with --loop until SIGINT/SIGTERM). Returns the exit code.
int serve_clip(const ServeArgs& args, const recorder::ClipContents& clip);

}  // namespace graspd::tools::clip_replay
