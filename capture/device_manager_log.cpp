// The device manager's open-failure log: which failed attempts are worth a line, and what the line says; the texts
// of failures without a repeated device name or path.
#include "capture/device_manager_log.hpp"

#include <fmt/format.h>

namespace graspd::capture {
namespace {

bool is_power_of_two(std::uint64_t n) { return n != 0 && (n & (n - 1)) == 0; }

std::string seconds_text(core::Nanos ns) { return fmt::format("{:.1f} s", static_cast<double>(ns) / 1e9); }

}  // namespace

std::string status_reason(std::string_view why, const std::string& kind, const std::string& name) {
  if (why.starts_with(kind + " ")) why.remove_prefix(kind.size() + 1);
  if (why.starts_with(name + ": ")) why.remove_prefix(name.size() + 2);  // the gypsy driver's "gypsy NAME: "
  if (const std::string device = "device " + name + ": "; why.starts_with(device)) why.remove_prefix(device.size());
  return std::string(why);
}

std::string_view without_path(std::string_view message, const std::string& path) {
  if (!path.empty() && message.starts_with(path) && message.substr(path.size()).starts_with(": ")) {
    message.remove_prefix(path.size() + 2);
  }
  return message;
}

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

}  // namespace graspd::capture
