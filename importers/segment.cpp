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

}  // namespace

Segmentation segment_reaches(std::span<const std::optional<core::Vec3>> wrist,
                             std::span<const std::optional<core::Vec3>> object_center, double frequency_hz,
                             const SegmentParams& params) {
  Segmentation out;
  const std::size_t n = std::min(wrist.size(), object_center.size());
  std::vector<double> d(n, kNaN), speed(n, kNaN);
  for (std::size_t i = 0; i < n; ++i) {
    if (wrist[i] && object_center[i]) d[i] = core::distance(*wrist[i], *object_center[i]);
    if (i > 0 && i + 1 < n && wrist[i - 1] && wrist[i + 1]) {
      speed[i] = core::distance(*wrist[i + 1], *wrist[i - 1]) * frequency_hz / 2.0;
    }
  }
  const std::vector<double> ds = moving_average(d, params.smooth_frames);
  const std::vector<double> vs = moving_average(speed, params.smooth_frames);
  std::vector<double> known;
  for (double v : ds) {
    if (!std::isnan(v)) known.push_back(v);
  }
  if (known.size() < 3) return out;
  out.near_m = percentile(known, 0.05);
  out.rest_m = percentile(known, 0.95);
  const double range = out.rest_m - out.near_m;
  if (!(range >= params.min_range_m)) return out;
  const double enter = out.near_m + params.enter_fraction * range;
  const double leave = out.near_m + params.leave_fraction * range;

  std::vector<Approach> approaches;
  bool inside = false, started_inside = false, seen = false;
  std::size_t entry = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (std::isnan(ds[i])) continue;
    if (!seen) {
      seen = true;
      started_inside = inside = ds[i] < enter;
      entry = i;
      continue;
    }
    if (!inside && ds[i] < enter) {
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
  if (inside && !started_inside) approaches.push_back({entry, n - 1, false});

  const auto is_rest = [&](std::size_t i) { return !std::isnan(vs[i]) && vs[i] < params.rest_speed_m_s; };
  const auto farthest = [&](std::size_t lo, std::size_t hi) {  // frame of largest d in [lo, hi]
    std::size_t best = lo;
    for (std::size_t i = lo; i <= hi; ++i) {
      if (!std::isnan(ds[i]) && (std::isnan(ds[best]) || ds[i] > ds[best])) best = i;
    }
    return best;
  };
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
    const std::size_t next = last ? n - 1 : approaches[a + 1].entry;
    s.end = ap.exit;
    while (s.end < next && !is_rest(s.end)) ++s.end;
    if (!last && s.end == next) s.end = farthest(ap.exit, next);  // never at rest before the next: split at the turn
    lo = s.end + 1;
    out.segments.push_back(s);
  }
  return out;
}

}  // namespace graspd::importers
