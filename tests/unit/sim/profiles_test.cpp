// Minimum-jerk and grip-aperture profile properties.
#include "drivers/sim/profiles.hpp"

#include <gtest/gtest.h>

namespace graspd::drivers::sim {
namespace {

TEST(MinJerk, StartsAndEndsAtRestWithZeroVelocityAndAcceleration) {
  EXPECT_DOUBLE_EQ(min_jerk(0.0), 0.0);
  EXPECT_DOUBLE_EQ(min_jerk(1.0), 1.0);
  EXPECT_DOUBLE_EQ(min_jerk_velocity(0.0), 0.0);
  EXPECT_DOUBLE_EQ(min_jerk_velocity(1.0), 0.0);
  const double h = 1e-4;
  const double acc0 = (min_jerk(2 * h) - 2 * min_jerk(h) + min_jerk(0.0)) / (h * h);
  const double acc1 = (min_jerk(1.0) - 2 * min_jerk(1.0 - h) + min_jerk(1.0 - 2 * h)) / (h * h);
  EXPECT_NEAR(acc0, 0.0, 1e-2);
  EXPECT_NEAR(acc1, 0.0, 1e-2);
}

TEST(MinJerk, IsSymmetricMonotonicWithBellShapedVelocityPeakingAtHalfway) {
  double last = 0.0, peak_v = 0.0, peak_tau = 0.0;
  for (int i = 1; i <= 1000; ++i) {
    const double tau = i / 1000.0;
    EXPECT_GE(min_jerk(tau), last);
    last = min_jerk(tau);
    EXPECT_NEAR(min_jerk(tau) + min_jerk(1.0 - tau), 1.0, 1e-12);
    if (min_jerk_velocity(tau) > peak_v) peak_v = min_jerk_velocity(tau), peak_tau = tau;
  }
  EXPECT_NEAR(peak_tau, 0.5, 1e-3);
  EXPECT_NEAR(peak_v, 1.875, 1e-6);
  // The velocity is the derivative of the position.
  for (double tau : {0.1, 0.3, 0.5, 0.8}) {
    const double d = (min_jerk(tau + 1e-6) - min_jerk(tau - 1e-6)) / 2e-6;
    EXPECT_NEAR(min_jerk_velocity(tau), d, 1e-6);
  }
}

TEST(ApertureProfile, PeaksAtTheGivenFractionAndClosesOntoTheGraspWidth) {
  ApertureProfile p{0.045, 0.095, 0.062, 0.65};
  EXPECT_DOUBLE_EQ(p.at(0.0), 0.045);
  EXPECT_DOUBLE_EQ(p.at(1.0), 0.062);
  double best = 0.0, best_tau = 0.0;
  for (int i = 0; i <= 1000; ++i) {
    const double tau = i / 1000.0;
    if (p.at(tau) > best) best = p.at(tau), best_tau = tau;
  }
  EXPECT_NEAR(best, 0.095, 1e-9);
  EXPECT_NEAR(best_tau, 0.65, 1e-3);
  // Opening before the peak, closing after it.
  EXPECT_LT(p.at(0.3), p.at(0.5));
  EXPECT_GT(p.at(0.8), p.at(0.9));
}

}  // namespace
}  // namespace graspd::drivers::sim
