// Names for graspd's threads (capture/thread_name.hpp), under the daemon's namespace for the server's threads.
#pragma once

#include "capture/thread_name.hpp"

namespace graspd::daemon {

using capture::name_this_thread;

}  // namespace graspd::daemon
