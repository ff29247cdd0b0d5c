// Clip replay's clock fits, started as warm as the recorder's (see clip_replay_clock.hpp).
#include "recorder/clip_replay_clock.hpp"

#include <algorithm>

#include <fmt/format.h>

namespace graspd::recorder {
namespace {

const char* device_word(v1::ClipDevice device) {
  return device == v1::CLIP_DEVICE_CYBERGLOVE ? "glove" : "exoskeleton";
}

// The host time of the first sign, at or before first_host_ns, that the device was opened inside the take: its own
// host→device chunks (the drivers write only while opening) or a DEVICE_BACK event.
std::optional<core::Nanos> reopened_at(const ClipContents& clip, v1::ClipDevice device, core::Nanos first_host_ns) {
  for (const OffsetRaw& o : clip.raw) {
    const v1::RawChunk& r = o.raw;
    if (r.device() == device && !r.startup() && r.direction() == v1::RAW_DIRECTION_TO_DEVICE &&
        r.host_ns() <= first_host_ns) {
      return r.host_ns();
    }
  }
  for (const v1::TrialEvent& e : clip.events) {
    if (e.kind() == v1::TRIAL_EVENT_DEVICE_BACK && e.device() == device && e.host_ns() <= first_host_ns) {
      return e.host_ns();
    }
  }
  return std::nullopt;
}

}  // namespace

core::Nanos median_period_ns(std::span<const ClockObservation> observations) {
  std::vector<core::Nanos> steps;
  for (std::size_t i = 1; i < observations.size(); ++i) {
    const core::Nanos step = observations[i].device_ns - observations[i - 1].device_ns;
    if (step > 0) steps.push_back(step);
  }
  if (steps.empty()) return 0;
  const auto mid = steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2);
  std::nth_element(steps.begin(), mid, steps.end());
  return *mid;
}

SegmentLine::SegmentLine(std::span<const ClockObservation> observations, const fusion::ClockOptions& options)
    : reverse_(options) {
  // Backwards in time, as the fit's forward order with both clocks negated: a device reset (forward, device time
  // stepping back) is a step back here too and restarts the fit, so what is left at the end is the first segment.
  for (auto it = observations.rbegin(); it != observations.rend(); ++it) {
    const std::uint64_t resets = reverse_.stats().resets;
    reverse_.update(-it->device_ns, -it->host_ns);
    if (reverse_.stats().resets != resets) segment_ = 0;
    ++segment_;
  }
}

core::Nanos SegmentLine::host_at(core::Nanos device_ns) const { return -reverse_.map(-device_ns).value_or(0); }

std::vector<ClockObservation> SegmentLine::priors(core::Nanos first_device_ns, std::size_t count,
                                                  core::Nanos period_ns) const {
  std::vector<ClockObservation> out;
  if (segment_ == 0 || period_ns <= 0) return out;
  out.reserve(count);
  for (std::size_t j = count; j > 0; --j) {
    const core::Nanos device_ns = first_device_ns - static_cast<core::Nanos>(j) * period_ns;
    out.push_back({device_ns, host_at(device_ns)});
  }
  return out;
}

ClockWarmup warmth_of(const ClipContents& clip, v1::ClipDevice device, FirstSample first, core::Nanos period_ns) {
  ClockWarmup w;
  const char* name = device_word(device);
  if (const auto at = reopened_at(clip, device, first.arrival_ns)) {
    w.why = fmt::format("cold: the {} was opened inside the take ({:.3f} s before its first sample), so the "
                        "recorder's fit started with the take's samples too",
                        name, static_cast<double>(first.arrival_ns - *at) / 1e9);
    return w;
  }
  if (clip.header) {
    for (const v1::ClipStartup& s : clip.header->startup()) {
      if (s.device() != device || s.live_ns() <= 0 || period_ns <= 0) continue;
      const core::Nanos since_ns = std::max<core::Nanos>(first.line_ns - s.live_ns(), 0);
      const auto sent = static_cast<std::size_t>(std::max<core::Nanos>(since_ns / period_ns - 1, 0));
      w.prior_observations = std::min(sent, kWarmPriorObservations);
      w.why = fmt::format("{}: the take's start-up exchange says the {} went live {:.3f} s before its first sample",
                          sent == 0 ? "cold" : "warm", name, static_cast<double>(since_ns) / 1e9);
      return w;
    }
  }
  w.prior_observations = kWarmPriorObservations;
  w.why = fmt::format("warm: the {} streamed before the take (not opened inside it)", name);
  return w;
}

}  // namespace graspd::recorder
