// Synthetic grasp motion (see synthetic.hpp).
#include "matcher/synthetic.hpp"

#include <cmath>
#include <cstdio>

namespace graspd::matcher {

namespace {

struct Walk {  // one joint angle: a random walk with momentum, pulled toward a target
  double angle = 0.0;
  double rate = 0.0;
  void step(std::mt19937_64& rng, double target, double pull, double noise) {
    std::normal_distribution<double> n(0.0, noise);
    rate = 0.9 * rate + pull * (target - angle) + n(rng);
    angle += rate;
  }
};

core::Vec3 direction(double azimuth, double elevation) {
  return {std::cos(elevation) * std::cos(azimuth), std::cos(elevation) * std::sin(azimuth), std::sin(elevation)};
}

}  // namespace

ClipFrames synthetic_clip(std::mt19937_64& rng, const std::string& id, int angle_deg, const SyntheticParams& p) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> n(0.0, 1.0);
  const double goal = angle_deg * M_PI / 180.0;
  const core::Vec3 shoulder{0.0, -0.2, 1.4};
  // Upper-arm and forearm directions start hanging down and reach forward toward the object's angle.
  Walk ua_az{-M_PI / 2 + 0.3 * u(rng)}, ua_el{-1.3 + 0.1 * u(rng)}, fa_az{-M_PI / 2 + 0.3 * u(rng)}, fa_el{-1.2 + 0.1 * u(rng)};
  const double t_grasp = 0.55 + 0.1 * u(rng);
  const double close_rate = 12.0 + 4.0 * u(rng);
  ClipFrames clip{id, {}};
  clip.frames.reserve(p.frames_per_clip);
  for (std::size_t i = 0; i < p.frames_per_clip; ++i) {
    const double t = static_cast<double>(i) / static_cast<double>(p.frames_per_clip);
    const double reach = std::min(1.0, t / t_grasp);
    ua_az.step(rng, -0.3 + 0.5 * goal * reach, 0.002, 0.0015);
    ua_el.step(rng, -1.3 + 1.0 * reach, 0.002, 0.0015);
    fa_az.step(rng, -0.1 + 0.8 * goal * reach, 0.002, 0.002);
    fa_el.step(rng, -1.2 + 1.2 * reach, 0.002, 0.002);
    ClipFrame f;
    f.t_ns = static_cast<core::Nanos>(i) * 8'333'333;  // 120 Hz
    f.arm.shoulder_m = shoulder;
    f.arm.elbow_m = shoulder + direction(ua_az.angle, ua_el.angle) * 0.30;
    f.arm.wrist_m = f.arm.elbow_m + direction(fa_az.angle, fa_el.angle) * 0.25;
    f.cf = 1.0 / (1.0 + std::exp((t - t_grasp) * close_rate)) + 0.02 * n(rng);
    if (i % p.interval == 0) {  // only tagged frames need a hand
      f.hand.angles_rad.resize(p.hand_angles);
      for (std::size_t j = 0; j < p.hand_angles; ++j) {
        f.hand.angles_rad[j] = (1.0 - f.cf) * (0.4 + 1.2 * static_cast<double>(j % 4) / 3.0) + 0.01 * n(rng);
      }
      if (p.keypoints) {
        std::array<core::Vec3, kKeypoints> k;
        for (int j = 0; j < kKeypoints; ++j) {
          const double reach_m = j < 5 ? 0.04 + 0.12 * f.cf : 0.03;
          k[j] = f.arm.wrist_m + direction(0.4 * j, 0.1 * j) * reach_m;
        }
        f.hand.keypoints_m = k;
      }
    }
    clip.frames.push_back(std::move(f));
  }
  return clip;
}

std::vector<Tag> synthetic_tags(std::size_t count, std::uint64_t seed, const SyntheticParams& p) {
  std::mt19937_64 rng(seed);
  std::vector<Tag> tags;
  tags.reserve(count + p.frames_per_clip / p.interval + 1);
  for (std::size_t c = 0; tags.size() < count; ++c) {
    const int angle = static_cast<int>(c % 4) * 30;
    char id[64];
    std::snprintf(id, sizeof id, "S%02zu-a%02d-t%02zu-c%05zu", (c / 40) % 100, angle, (c / 4) % 10, c);
    for (Tag& t : tag_clip(synthetic_clip(rng, id, angle, p), p.interval, p.object ? &*p.object : nullptr)) {
      if (tags.size() == count) break;
      tags.push_back(std::move(t));
    }
  }
  return tags;
}

ArmComponents perturbed_arm(std::mt19937_64& rng, const Tag& near, double noise) {
  std::normal_distribution<double> n(0.0, noise);
  auto jitter = [&](const core::Vec3& v, double scale) {
    return v + core::Vec3{n(rng), n(rng), n(rng)} * scale;
  };
  return {jitter(near.arm.velocity, core::norm(near.arm.velocity) + 1e-9), jitter(near.arm.pole, core::norm(near.arm.pole) + 1e-9),
          jitter(near.arm.forearm, core::norm(near.arm.forearm))};
}

}  // namespace graspd::matcher
