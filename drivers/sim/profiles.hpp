// Time profiles of a reach-to-grasp movement: the minimum-jerk position profile (Flash & Hogan 1985) and the
// hand-aperture profile that opens to a peak at ~60–70 % of the reach and then closes onto the object.
#pragma once

namespace graspd::drivers::sim {

// Minimum-jerk normalised position s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ for τ in [0, 1] (clamped outside): s(0) = 0,
// s(1) = 1, zero velocity and acceleration at both ends, peak velocity 1.875 at τ = 0.5.
double min_jerk(double tau);
// ds/dτ.
double min_jerk_velocity(double tau);

// Grip aperture (metres) over a reach of normalised time τ: from `rest_m` up to `peak_m` at τ = peak_fraction
// (a minimum-jerk opening), then down to `grasp_m` at τ = 1 (a minimum-jerk closure). Clamped outside [0, 1].
struct ApertureProfile {
  double rest_m = 0.05;
  double peak_m = 0.10;
  double grasp_m = 0.06;
  double peak_fraction = 0.65;

  double at(double tau) const;
};

}  // namespace graspd::drivers::sim
