// The CyberGlove III hi-res stream's time code ("HH:MM:SS:FF:n", docs/device-cyberglove.md "CyberGlove III
// high-resolution records") as device time: the glove's clock in ns, sub-frame resolution 1/(30·m) s for the
// `1m` multiplier m, unwrapped across midnight (HH wraps at 24) so it keeps increasing for the whole session.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>

#include "core/time.hpp"
#include "drivers/cyberglove/codec.hpp"

namespace graspd::drivers::cyberglove {

struct Timecode {
  int hours = 0, minutes = 0, seconds = 0, frame = 0, subframe = 0;
};

// "HH:MM:SS:FF:n": two digits each, colons, one digit n; HH < 24, MM, SS < 60, FF < 30, n < multiplier.
std::optional<Timecode> parse_timecode(std::span<const char, kHiresTimeChars> text, int multiplier);
// ns since 00:00:00:00:0 of the glove's day.
core::Nanos timecode_ns(const Timecode& tc, int multiplier);

class TimecodeClock {
 public:
  explicit TimecodeClock(int multiplier = 3) : multiplier_(multiplier) {}
  // Device ns of a record's time code (unwrapped: a jump back by more than 12 h is the next day); empty for a
  // malformed code (the record still counts, it just has no device time).
  std::optional<core::Nanos> to_ns(std::span<const char, kHiresTimeChars> text);
  void reset() { started_ = false; days_ = 0; }
  int multiplier() const { return multiplier_; }

 private:
  int multiplier_ = 3;
  bool started_ = false;
  core::Nanos last_ns_ = 0;  // within the day
  std::int64_t days_ = 0;
};

}  // namespace graspd::drivers::cyberglove
