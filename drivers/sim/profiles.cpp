// Minimum-jerk and grip-aperture profiles (see profiles.hpp).
#include "drivers/sim/profiles.hpp"

#include <algorithm>

namespace graspd::drivers::sim {

double min_jerk(double tau) {
  const double t = std::clamp(tau, 0.0, 1.0);
  const double t3 = t * t * t;
  return t3 * (10.0 + t * (-15.0 + 6.0 * t));
}

double min_jerk_velocity(double tau) {
  if (tau <= 0.0 || tau >= 1.0) return 0.0;
  const double t2 = tau * tau;
  return 30.0 * t2 * (1.0 - tau) * (1.0 - tau);
}

double ApertureProfile::at(double tau) const {
  const double t = std::clamp(tau, 0.0, 1.0);
  const double p = std::clamp(peak_fraction, 0.05, 0.95);
  if (t <= p) return rest_m + (peak_m - rest_m) * min_jerk(t / p);
  return peak_m + (grasp_m - peak_m) * min_jerk((t - p) / (1.0 - p));
}

}  // namespace graspd::drivers::sim
