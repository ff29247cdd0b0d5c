// Simulated session timeline and device clock models (see session.hpp).
#include "drivers/sim/session.hpp"

#include <algorithm>
#include <cmath>

namespace graspd::drivers::sim {

core::Nanos DeviceClockModel::device_ns(core::Nanos true_ns) const {
  const long double d = static_cast<long double>(true_ns) * (1.0L + static_cast<long double>(drift_ppm) * 1e-6L);
  return static_cast<core::Nanos>(std::llround(d));
}

core::Nanos DeviceClockModel::true_ns(core::Nanos device_ns) const {
  const long double t = static_cast<long double>(device_ns) / (1.0L + static_cast<long double>(drift_ppm) * 1e-6L);
  return static_cast<core::Nanos>(std::llround(t));
}

std::vector<TrialSpec> protocol_trials(const GraspObject& object, int attempts, std::uint64_t seed) {
  std::vector<TrialSpec> specs;
  SimRandom rng(seed);
  for (int angle : {0, 30, 60, 90}) {
    for (int a = 0; a < attempts; ++a) {
      TrialSpec s;
      s.object = object;
      s.angle_deg = angle;
      s.attempt = a;
      s.seed = rng.next_u64();
      specs.push_back(s);
    }
  }
  return specs;
}

std::vector<core::Vec3> default_object_sizes() {
  return {{0.025, 0.025, 0.15}, {0.06, 0.06, 0.12}, {0.09, 0.09, 0.12}};
}

double default_grasp_margin_m(const core::Vec3& size_m) {
  return size_m.z >= 2.5 * std::min(size_m.x, size_m.y) ? 0.10 : 0.0;
}

core::Result<TrialSequence> TrialSequence::create(const core::Subject& subject, const SubjectStyle& style,
                                                  const std::vector<TrialSpec>& specs, bool loop) {
  if (specs.empty()) return core::make_error("sim: a session needs at least one trial");
  TrialSequence seq;
  seq.subject_ = subject;
  seq.loop_ = loop;
  core::Nanos t = 0;
  for (const TrialSpec& spec : specs) {
    auto trial = ReachTrial::create(subject, style, spec);
    if (!trial) return trial.error();
    seq.starts_.push_back(t);
    t += trial->duration_ns();
    seq.trials_.push_back(std::move(*trial));
  }
  seq.starts_.push_back(t);
  return seq;
}

SessionSample TrialSequence::at(core::Nanos t_ns) const {
  const core::Nanos pass = pass_duration_ns();
  core::Nanos t = std::max<core::Nanos>(0, t_ns);
  core::Nanos base = 0;
  if (t >= pass) {
    if (!loop_) t = pass;
    else base = (t / pass) * pass, t -= base;
  }
  // The trial whose [start, next start) holds t (the last one for t == pass).
  const auto it = std::upper_bound(starts_.begin(), starts_.end() - 1, t);
  const std::size_t i = static_cast<std::size_t>(std::max<std::ptrdiff_t>(0, (it - starts_.begin()) - 1));
  SessionSample s;
  s.trial = i;
  s.trial_start_ns = base + starts_[i];
  s.truth = trials_[i].at(t - starts_[i]);
  return s;
}

}  // namespace graspd::drivers::sim
