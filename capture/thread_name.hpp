// Names for graspd's threads, as `top -H`, `ps -L`, /proc/<pid>/task/*/comm and perf show them: "deliver" (a
// delivery shard's loop), "dev <name>" (a device's reader), "rec-tick" (the session ticker), and "io" for the
// server's loop when it has a thread of its own (in graspd it runs on the main thread, which keeps the process's
// name). Linux keeps 15 bytes of a name; longer ones are cut.
#pragma once

#include <string_view>

namespace graspd::capture {

void name_this_thread(std::string_view name);

}  // namespace graspd::capture
