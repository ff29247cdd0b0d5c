// The device manager's open-failure log: which failed attempts are worth a line, and what the line says.
#include "daemon/device_manager_log.hpp"

#include <fmt/format.h>

namespace graspd::daemon {
namespace {

bool is_power_of_two(std::uint64_t n) { return n != 0 && (n & (n - 1)) == 0; }

std::string seconds_text(core::Nanos ns) { return fmt::format("{:.1f} s", static_cast<double>(ns) / 1e9); }

}  // namespace

std::optional<std::string> OpenFailureLog::failed(std::string_view reason, core::Nanos now_ns) {
  if (attempts_ == 0) first_ns_ = now_ns;
  ++attempts_;
  if (reason != reason_) {
    const bool changed = attempts_ > 1;
    reason_ = std::string(reason);
    same_ = 1;
    logged_ns_ = now_ns;
    if (!changed) return reason_;
    return fmt::format("{} (now; {} failed attempts in {})", reason_, attempts_, seconds_text(now_ns - first_ns_));
  }
  ++same_;
  if (!is_power_of_two(same_) && now_ns - logged_ns_ < max_quiet_ns_) return std::nullopt;
  logged_ns_ = now_ns;
  return fmt::format("still failing: {} failed attempts in {}: {}", attempts_, seconds_text(now_ns - first_ns_),
                     reason_);
}

std::optional<std::string> OpenFailureLog::recovered(core::Nanos now_ns) {
  if (attempts_ == 0) return std::nullopt;
  std::string line = fmt::format("open again after {} failed attempts in {} (last: {})", attempts_,
                                 seconds_text(now_ns - first_ns_), reason_);
  attempts_ = same_ = 0;
  reason_.clear();
  return line;
}

}  // namespace graspd::daemon
