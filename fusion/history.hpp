// A timestamped history of one stream's state (a ring buffer) that answers "the state at time t": interpolated
// between the samples around t, extrapolated a bounded distance past either end (flagged), or stale when t is
// out of reach — never invented (as Monado's relation history does).
#pragma once

#include <algorithm>
#include <cstddef>
#include <optional>
#include <vector>

#include "core/time.hpp"

namespace graspd::fusion {

enum class Reach {
  interpolated,  // t lies between two samples no farther apart than max_gap_ns (or on a sample)
  extrapolated,  // t lies within max_extrapolation_ns past the newest / before the oldest sample, or of a gap's edge
  stale,         // no sample close enough: no value
};

struct HistoryOptions {
  std::size_t capacity = 512;                         // samples kept (≈ 4 s of exoskeleton at 120 Hz)
  core::Nanos max_extrapolation_ns = 20 * core::kNsPerMs;
  core::Nanos max_gap_ns = 100 * core::kNsPerMs;      // wider gaps between samples are not interpolated across
};

template <class T>
struct StateAt {
  Reach reach = Reach::stale;
  std::optional<T> value;  // empty when stale
};

// Interpolation of a state: a + (b − a)·f, where f may lie outside [0, 1] for extrapolation. By default
// `lerp_state(a, b, f)` found by argument-dependent lookup; pass another functor as History's Lerp otherwise.
struct AdlLerp {
  template <class T>
  T operator()(const T& a, const T& b, double f) const {
    return lerp_state(a, b, f);
  }
};

template <class T, class Lerp = AdlLerp>
class History {
 public:
  explicit History(HistoryOptions options = {})
      : options_(options), times_(std::max<std::size_t>(options.capacity, 2)), values_(times_.size()) {}

  // Appends a sample. Times must not decrease: an older sample is refused (false); an equal time replaces.
  bool push(core::Nanos t_ns, const T& value) {
    if (size_ > 0) {
      const core::Nanos newest = times_[index(size_ - 1)];
      if (t_ns < newest) return false;
      if (t_ns == newest) {
        values_[index(size_ - 1)] = value;
        return true;
      }
    }
    if (size_ == times_.size()) {
      head_ = (head_ + 1) % times_.size();
      --size_;
    }
    times_[index(size_)] = t_ns;
    values_[index(size_)] = value;
    ++size_;
    return true;
  }

  StateAt<T> at(core::Nanos t_ns) const {
    if (size_ == 0) return {};
    const core::Nanos oldest = times_[index(0)], newest = times_[index(size_ - 1)];
    if (t_ns >= newest) return beyond(size_ - 1, t_ns - newest, size_ >= 2 ? size_ - 2 : size_ - 1, t_ns);
    if (t_ns < oldest) return beyond(0, oldest - t_ns, size_ >= 2 ? 1 : 0, t_ns);
    // First sample after t (binary search over the ring in time order).
    std::size_t lo = 0, hi = size_ - 1;  // times(lo) <= t < times(hi)
    while (hi - lo > 1) {
      const std::size_t mid = lo + (hi - lo) / 2;
      (times_[index(mid)] <= t_ns ? lo : hi) = mid;
    }
    const core::Nanos ta = times_[index(lo)], tb = times_[index(hi)];
    if (t_ns == ta) return {Reach::interpolated, values_[index(lo)]};
    if (tb - ta <= options_.max_gap_ns) {
      const double f = static_cast<double>(t_ns - ta) / static_cast<double>(tb - ta);
      return {Reach::interpolated, Lerp{}(values_[index(lo)], values_[index(hi)], f)};
    }
    // Inside a gap: reach out from the nearer edge, holding its value, if it is close enough.
    const bool near_a = t_ns - ta <= tb - t_ns;
    if ((near_a ? t_ns - ta : tb - t_ns) > options_.max_extrapolation_ns) return {};
    return {Reach::extrapolated, values_[index(near_a ? lo : hi)]};
  }

  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  std::optional<core::Nanos> newest_ns() const {
    return size_ ? std::optional<core::Nanos>(times_[index(size_ - 1)]) : std::nullopt;
  }
  std::optional<core::Nanos> oldest_ns() const {
    return size_ ? std::optional<core::Nanos>(times_[index(0)]) : std::nullopt;
  }
  void clear() { head_ = size_ = 0; }
  const HistoryOptions& options() const { return options_; }

 private:
  std::size_t index(std::size_t i) const { return (head_ + i) % times_.size(); }

  // t is `distance` past the end sample `end` (on the far side from `other`, its neighbour).
  StateAt<T> beyond(std::size_t end, core::Nanos distance, std::size_t other, core::Nanos t_ns) const {
    if (distance == 0) return {Reach::interpolated, values_[index(end)]};
    if (distance > options_.max_extrapolation_ns) return {};
    const core::Nanos te = times_[index(end)], to = times_[index(other)];
    const core::Nanos span = te > to ? te - to : to - te;
    if (other == end || span == 0 || span > options_.max_gap_ns) return {Reach::extrapolated, values_[index(end)]};
    // Linear through the two end samples.
    const double f = static_cast<double>(t_ns - to) / static_cast<double>(te - to);
    return {Reach::extrapolated, Lerp{}(values_[index(other)], values_[index(end)], f)};
  }

  HistoryOptions options_;
  std::vector<core::Nanos> times_;
  std::vector<T> values_;
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

}  // namespace graspd::fusion
