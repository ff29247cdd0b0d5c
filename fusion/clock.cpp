// Device → host clock fit (see clock.hpp).
#include "fusion/clock.hpp"

#include <algorithm>
#include <cmath>

namespace graspd::fusion {

void DeviceClock::reset() {
  *this = DeviceClock(options_);
}

void DeviceClock::restart(core::Nanos device_ns, core::Nanos host_ns) {
  x0_ = device_ns;
  y0_ = host_ns;
  w_ = mx_ = my_ = cxx_ = cxy_ = 0;
  fitted_ = 0;
  outlier_run_ = 0;
  started_ = true;
}

void DeviceClock::add(long double x, long double y) {
  const long double lambda = options_.forgetting;
  w_ = lambda * w_ + 1.0L;
  const long double dx = x - mx_;
  mx_ += dx / w_;
  my_ += (y - my_) / w_;
  cxx_ = lambda * cxx_ + dx * (x - mx_);
  cxy_ = lambda * cxy_ + dx * (y - my_);
  ++fitted_;
}

double DeviceClock::slope() const {
  if (fitted_ < options_.warmup || !(cxx_ > 0)) return 1.0;
  const double s = static_cast<double>(cxy_ / cxx_);
  return std::clamp(s, 1.0 - options_.max_drift, 1.0 + options_.max_drift);
}

long double DeviceClock::predict(long double x) const {
  if (fitted_ < options_.warmup) return x + (my_ - mx_);  // slope 1 until warmed up: mean offset
  return my_ + static_cast<long double>(slope()) * (x - mx_);
}

std::optional<core::Nanos> DeviceClock::map(core::Nanos device_ns) const {
  if (!started_ || fitted_ == 0) return std::nullopt;
  const long double x = static_cast<long double>(device_ns - x0_);
  return y0_ + static_cast<core::Nanos>(std::llround(predict(x)));
}

// True when the run of outliers so far agrees on one new offset (a step), not a burst of late arrivals
// (whose residuals fall by a sample period each).
bool DeviceClock::note_outlier(long double residual) {
  if (outlier_run_ == 0 || std::fabs(residual - run_min_) > options_.outlier_ns / 2.0L ||
      std::fabs(residual - run_max_) > options_.outlier_ns / 2.0L) {
    outlier_run_ = 0;
    run_min_ = run_max_ = residual;
  }
  ++outlier_run_;
  run_min_ = std::min(run_min_, residual);
  run_max_ = std::max(run_max_, residual);
  return outlier_run_ >= options_.reset_after;
}

core::Nanos DeviceClock::update(core::Nanos device_ns, core::Nanos host_ns) {
  ++stats_.observations;
  if (!started_ || device_ns < last_device_ns_) {
    if (started_) ++stats_.resets;
    restart(device_ns, host_ns);
  }
  last_device_ns_ = device_ns;
  const long double x = static_cast<long double>(device_ns - x0_);
  const long double y = static_cast<long double>(host_ns - y0_);
  const long double residual = fitted_ > 0 ? y - predict(x) : 0.0L;
  bool outlier = std::fabs(residual) > static_cast<long double>(options_.outlier_ns);
  if (outlier) {
    ++stats_.outliers;
    if (note_outlier(residual)) {
      ++stats_.resets;
      restart(device_ns, host_ns);
      add(0, 0);
      outlier = false;
    }
  } else {
    outlier_run_ = 0;
    add(x, y);
  }
  core::Nanos out = *map(device_ns);
  // A sample cannot have been taken after it arrived: an outlier that the old line puts in the future is
  // placed at its arrival instead (the device clock jumped ahead).
  if (outlier) out = std::min(out, host_ns);
  if (last_out_ && out < *last_out_) {
    out = *last_out_;
    ++stats_.held;
  }
  last_out_ = out;
  return out;
}

core::Nanos StreamClock::map(std::optional<core::Nanos> device_ns, core::Nanos host_ns) {
  core::Nanos t = device_ns ? clock_.update(*device_ns, host_ns) : host_ns;
  if (last_ && t < *last_) t = *last_;
  last_ = t;
  return t;
}

}  // namespace graspd::fusion
