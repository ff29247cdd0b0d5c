#include "tests/unit/recorder/session_fixtures.hpp"

#include <string>

#include "tests/support/fixture_subject.hpp"

namespace graspd::recorder::testing {

SessionPlan session_plan_of(std::uint32_t attempts) {
  SessionPlan plan;
  plan.subject = graspd::testing::load_fixture_subject("S01.toml");
  plan.object = {"cup", {0.45, 0.0, 0.95}, {0.08, 0.08, 0.12}};
  plan.angles_deg = {0};
  plan.attempts = attempts;
  return plan;
}

void feed_session(SessionRecorder& rec, core::Nanos from_ns, core::Nanos to_ns, SessionFeed& feed) {
  constexpr core::Nanos kStep = 10 * core::kNsPerMs;
  for (core::Nanos t = from_ns; t < to_ns; t += kStep) {
    v1::RawChunk r;
    r.set_direction(v1::RAW_DIRECTION_FROM_DEVICE);
    r.set_host_ns(t);
    r.set_data(std::string(64, 'x'));
    r.set_device(v1::CLIP_DEVICE_GYPSY);
    rec.on_raw(r, t);
    if (!feed.glove) continue;
    r.set_device(v1::CLIP_DEVICE_CYBERGLOVE);
    rec.on_raw(r, t);
    feed.wrist_x_m += feed.speed_mps * 0.010;
    fusion::FusedFrame f;
    f.t_ns = t;
    f.wrist = {feed.wrist_x_m, 0.0, 1.0};
    rec.on_frame(f, t);
  }
}

}  // namespace graspd::recorder::testing
