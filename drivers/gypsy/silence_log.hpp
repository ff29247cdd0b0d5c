// What the Gypsy driver logs while its port is open but no frames come (suit off, cable to the suit loose): the
// first silence at once, the silences after each reopen only after 2, 4, 8 ... of them (or max_quiet_ns), the
// first frame after them once. Pure: returns the text, the driver logs it.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "core/time.hpp"

namespace graspd::drivers::gypsy {

class SilenceLog {
 public:
  explicit SilenceLog(core::Nanos max_quiet_ns = 5 * 60 * core::kNsPerSec) : max_quiet_ns_(max_quiet_ns) {}

  // The link went silent once more. `since_ns`: the last frame, or the open when none came since (used for the
  // first silence of a run). Returns the text to log at warn, or nothing when this repeat is not to be logged.
  std::optional<std::string> silent(core::Nanos since_ns, core::Nanos now_ns);
  // A frame arrived. Returns the text to log once at info when silences came before it, else nothing.
  std::optional<std::string> frame(core::Nanos now_ns);

  std::uint64_t silences() const { return silences_; }  // since the last frame

 private:
  core::Nanos max_quiet_ns_;
  std::uint64_t silences_ = 0;   // silences since the last frame
  core::Nanos since_ns_ = 0;     // the last frame (or the open) before the first of them
  core::Nanos logged_ns_ = 0;    // the last line returned
};

}  // namespace graspd::drivers::gypsy
