// What the device manager logs about a device that cannot be opened: the first failure at once, the same failure
// again only after 2, 4, 8 ... attempts (or when max_quiet_ns passed), a changed reason at once, the recovery once;
// and the texts that say each of device, path, step and reason once.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "core/time.hpp"

namespace graspd::capture {

// A failure as a device's status message says it: the transport's or the lookup's own words ("PATH: CALL: REASON",
// "udev symlink P is absent"), without the drivers' "KIND " / "KIND NAME: " or the lookup's "device NAME: " before
// them (the status names the device and its kind).
std::string status_reason(std::string_view why, const std::string& kind, const std::string& name);

// A message for a log line that names the path already ("device NAME (PATH): "): without that path before it.
std::string_view without_path(std::string_view message, const std::string& path);

class OpenFailureLog {
 public:
  explicit OpenFailureLog(core::Nanos max_quiet_ns = 5 * 60 * core::kNsPerSec) : max_quiet_ns_(max_quiet_ns) {}

  // One failed attempt. Returns the text to log at warn, or nothing when this repeat is not to be logged.
  std::optional<std::string> failed(std::string_view reason, core::Nanos now_ns);
  // A successful open. Returns the text to log once when attempts had failed before it, else nothing.
  std::optional<std::string> recovered(core::Nanos now_ns);

  std::uint64_t failing_attempts() const { return attempts_; }  // since the last success

 private:
  core::Nanos max_quiet_ns_;
  std::string reason_;            // the last failure's reason
  std::uint64_t attempts_ = 0;    // failed attempts since the last success
  std::uint64_t same_ = 0;        // of which with reason_ in a row
  core::Nanos first_ns_ = 0;      // the first failed attempt since the last success
  core::Nanos logged_ns_ = 0;     // the last line returned
};

}  // namespace graspd::capture
