// CyberGlove III hi-res time code → device ns (see timecode.hpp).
#include "drivers/cyberglove/timecode.hpp"

namespace graspd::drivers::cyberglove {
namespace {

constexpr core::Nanos kDayNs = 24LL * 3600 * core::kNsPerSec;

std::optional<int> two_digits(std::span<const char, kHiresTimeChars> t, std::size_t at) {
  const char a = t[at], b = t[at + 1];
  if (a < '0' || a > '9' || b < '0' || b > '9') return std::nullopt;
  return (a - '0') * 10 + (b - '0');
}

}  // namespace

std::optional<Timecode> parse_timecode(std::span<const char, kHiresTimeChars> t, int multiplier) {
  for (std::size_t colon : {2u, 5u, 8u, 11u}) {
    if (t[colon] != ':') return std::nullopt;
  }
  const auto h = two_digits(t, 0), m = two_digits(t, 3), s = two_digits(t, 6), f = two_digits(t, 9);
  const char n = t[12];
  if (!h || !m || !s || !f || n < '0' || n > '9') return std::nullopt;
  Timecode tc{*h, *m, *s, *f, n - '0'};
  if (tc.hours >= 24 || tc.minutes >= 60 || tc.seconds >= 60 || tc.frame >= 30 || tc.subframe >= multiplier) {
    return std::nullopt;
  }
  return tc;
}

core::Nanos timecode_ns(const Timecode& tc, int multiplier) {
  const std::int64_t secs = (tc.hours * 60LL + tc.minutes) * 60 + tc.seconds;
  const std::int64_t sub = static_cast<std::int64_t>(tc.frame) * multiplier + tc.subframe;  // of 30·m a second
  return secs * core::kNsPerSec + sub * core::kNsPerSec / (30LL * multiplier);
}

std::optional<core::Nanos> TimecodeClock::to_ns(std::span<const char, kHiresTimeChars> text) {
  const std::optional<Timecode> tc = parse_timecode(text, multiplier_);
  if (!tc) return std::nullopt;
  const core::Nanos t = timecode_ns(*tc, multiplier_);
  if (started_ && t < last_ns_ - kDayNs / 2) ++days_;
  started_ = true;
  last_ns_ = t;
  return days_ * kDayNs + t;
}

}  // namespace graspd::drivers::cyberglove
