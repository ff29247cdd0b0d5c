// The Gypsy driver's silence log: which silences are worth a line, and what the line says.
#include "drivers/gypsy/silence_log.hpp"

#include <fmt/format.h>

namespace graspd::drivers::gypsy {
namespace {

bool is_power_of_two(std::uint64_t n) { return n != 0 && (n & (n - 1)) == 0; }

std::string seconds_text(core::Nanos ns) { return fmt::format("{:.1f} s", static_cast<double>(ns) / 1e9); }

}  // namespace

std::optional<std::string> SilenceLog::silent(core::Nanos since_ns, core::Nanos now_ns) {
  if (silences_ == 0) since_ns_ = since_ns;
  ++silences_;
  if (silences_ == 1) {
    logged_ns_ = now_ns;
    return fmt::format("no frames for {} (suit switched off, or its cable loose?)", seconds_text(now_ns - since_ns_));
  }
  if (!is_power_of_two(silences_) && now_ns - logged_ns_ < max_quiet_ns_) return std::nullopt;
  logged_ns_ = now_ns;
  return fmt::format("still no frames: {} silences in {}", silences_, seconds_text(now_ns - since_ns_));
}

std::optional<std::string> SilenceLog::frame(core::Nanos now_ns) {
  if (silences_ == 0) return std::nullopt;
  std::string line = fmt::format("frames again after {} of silence ({} silence{})", seconds_text(now_ns - since_ns_),
                                 silences_, silences_ == 1 ? "" : "s");
  silences_ = 0;
  return line;
}

}  // namespace graspd::drivers::gypsy
