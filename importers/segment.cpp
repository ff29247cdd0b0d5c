// Reach segmentation by distance hysteresis and rest speed (segment.hpp).
#include "importers/segment.hpp"

#include <cmath>
#include <limits>

#include "importers/spread.hpp"

namespace graspd::importers {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<double> moving_average(const std::vector<double>& v, std::size_t window) {
  const std::size_t h = window / 2;
  std::vector<double> out(v.size(), kNaN);
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (std::isnan(v[i])) continue;
    double sum = 0.0;
    std::size_t n = 0;
    for (std::size_t k = i >= h ? i - h : 0; k <= i + h && k < v.size(); ++k) {
      if (!std::isnan(v[k])) sum += v[k], ++n;
    }
    out[i] = sum / static_cast<double>(n);
  }
  return out;
}

struct Approach {
  std::size_t entry, exit;  // first frame below enter; first frame above leave (or the last frame)
  bool left;
};

// Smoothed wrist-to-object distance and wrist speed per frame (NaN where unknown).
struct Signals {
  std::vector<double> distance_m, speed_m_s;
};

Signals signals(std::span<const std::optional<core::Vec3>> wrist, std::span<const std::optional<core::Vec3>> object,
                double frequency_hz, std::size_t smooth_frames) {
  const std::size_t n = std::min(wrist.size(), object.size());
  std::vector<double> d(n, kNaN), speed(n, kNaN);
  for (std::size_t i = 0; i < n; ++i) {
    if (wrist[i] && object[i]) d[i] = core::distance(*wrist[i], *object[i]);
    if (i > 0 && i + 1 < n && wrist[i - 1] && wrist[i + 1]) {
      speed[i] = core::distance(*wrist[i + 1], *wrist[i - 1]) * frequency_hz / 2.0;
    }
  }
  return {moving_average(d, smooth_frames), moving_average(speed, smooth_frames)};
}

// Hysteresis on d: below `enter` starts an approach, above `leave` ends it. One under way at the first known frame
// is counted in left_out_at_start instead.
std::vector<Approach> find_approaches(const std::vector<double>& ds, double enter, double leave, Segmentation& out) {
  std::vector<Approach> approaches;
  bool inside = false, started_inside = false, seen = false;
  std::size_t entry = 0;
  for (std::size_t i = 0; i < ds.size(); ++i) {
    if (std::isnan(ds[i])) continue;
    if (!seen) {
      seen = true;
      started_inside = inside = ds[i] < enter;
      entry = i;
    } else if (!inside && ds[i] < enter) {
      inside = true;
      entry = i;
    } else if (inside && ds[i] > leave) {
      inside = false;
      if (started_inside) {
        started_inside = false;
        ++out.left_out_at_start;
      } else {
        approaches.push_back({entry, i, true});
      }
    }
  }
  if (inside && !started_inside) approaches.push_back({entry, ds.size() - 1, false});
  return approaches;
}

// Onset, grasp and end of each approach (segment.hpp, steps 3 to 5).
std::vector<Segment> bound(const std::vector<Approach>& approaches, const Signals& sig, double rest_speed_m_s) {
  const std::vector<double>& ds = sig.distance_m;
  const auto is_rest = [&](std::size_t i) {
    return !std::isnan(sig.speed_m_s[i]) && sig.speed_m_s[i] < rest_speed_m_s;
  };
  const auto farthest = [&](std::size_t lo, std::size_t hi) {  // frame of largest d in [lo, hi]
    std::size_t best = lo;
    for (std::size_t i = lo; i <= hi; ++i) {
      if (!std::isnan(ds[i]) && (std::isnan(ds[best]) || ds[i] > ds[best])) best = i;
    }
    return best;
  };
  std::vector<Segment> out;
  std::size_t lo = 0;  // the first frame after the previous sequence
  for (std::size_t a = 0; a < approaches.size(); ++a) {
    const Approach& ap = approaches[a];
    Segment s;
    s.released = ap.left;
    s.onset = ap.entry;
    while (s.onset > lo && !is_rest(s.onset)) --s.onset;
    if (a == 0 && !is_rest(s.onset)) s.onset = farthest(0, ap.entry);
    s.grasp = ap.entry;
    for (std::size_t i = ap.entry; i <= ap.exit; ++i) {
      if (!std::isnan(ds[i]) && ds[i] < ds[s.grasp]) s.grasp = i;
    }
    s.closest_m = ds[s.grasp];
    const bool last = a + 1 == approaches.size();
    const std::size_t next = last ? ds.size() - 1 : approaches[a + 1].entry;
    s.end = ap.exit;
    while (s.end < next && !is_rest(s.end)) ++s.end;
    if (!last && s.end == next) s.end = farthest(ap.exit, next);  // never at rest before the next: split at the turn
    lo = s.end + 1;
    out.push_back(s);
  }
  return out;
}

}  // namespace

Segmentation segment_reaches(std::span<const std::optional<core::Vec3>> wrist,
                             std::span<const std::optional<core::Vec3>> object_center, double frequency_hz,
                             const SegmentParams& params) {
  Segmentation out;
  const Signals sig = signals(wrist, object_center, frequency_hz, params.smooth_frames);
  std::vector<double> known;
  for (double v : sig.distance_m) {
    if (!std::isnan(v)) known.push_back(v);
  }
  if (known.size() < 3) return out;
  out.near_m = percentile(known, 0.05);
  out.rest_m = percentile(known, 0.95);
  const double range = out.rest_m - out.near_m;
  if (!(range >= params.min_range_m)) return out;
  const std::vector<Approach> approaches = find_approaches(sig.distance_m, out.near_m + params.enter_fraction * range,
                                                           out.near_m + params.leave_fraction * range, out);
  out.segments = bound(approaches, sig, params.rest_speed_m_s);
  return out;
}

}  // namespace graspd::importers
