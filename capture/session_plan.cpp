// A guided session's plan from a SessionStart request (session_plan.hpp).
#include "capture/session_plan.hpp"

#include <cmath>
#include <ctime>

#include "matcher/zones.hpp"

namespace graspd::capture {

namespace v1 = graspd::v1;

namespace {

bool positive_box(const v1::Vec3& c, const v1::Vec3& s) {
  for (double v : {c.x(), c.y(), c.z(), s.x(), s.y(), s.z()}) {
    if (!std::isfinite(v)) return false;
  }
  return s.x() > 0 && s.y() > 0 && s.z() > 0;
}

}  // namespace

std::string default_session_id(const std::string& subject_id, const std::string& object) {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%dT%H%M%SZ", &tm);
  return subject_id + "-" + object + "-" + stamp;
}

bool plain_name(const std::string& s) {
  return !s.empty() && s != "." && s != ".." && s.find('/') == std::string::npos && s.find('\0') == std::string::npos;
}

core::Result<recorder::SessionPlan> session_plan(const v1::SessionStart& s, const core::Subject& subject,
                                                 const std::string& subject_toml) {
  if (s.object().empty()) return core::make_error("session_start.object: required");
  if (!s.has_object_center() || !s.has_object_size()) {
    return core::make_error(std::string("session_start.") + (s.has_object_center() ? "object_size" : "object_center") +
                            ": required (the object's box in the lab frame, metres)");
  }
  if (!positive_box(s.object_center(), s.object_size())) {
    return core::make_error("session_start.object_size: every edge must be finite and > 0 m");
  }
  if (auto why = matcher::margin_problem(s.object_margin_m())) {
    return core::make_error("session_start.object_margin_m: " + std::string(*why));
  }
  recorder::SessionPlan plan;
  plan.session_id = s.session_id().empty() ? default_session_id(subject.id, s.object()) : s.session_id();
  if (!plain_name(plan.session_id)) {
    return core::make_error("session_start.session_id: '" + plan.session_id + "' must be a plain name (no '/')");
  }
  plan.subject = subject;
  plan.subject_toml = subject_toml;
  plan.object = {s.object(), {s.object_center().x(), s.object_center().y(), s.object_center().z()},
                 {s.object_size().x(), s.object_size().y(), s.object_size().z()}, s.object_margin_m()};
  if (s.angles_deg_size() > 0) plan.angles_deg.assign(s.angles_deg().begin(), s.angles_deg().end());
  if (s.attempts() > 0) plan.attempts = s.attempts();
  plan.shuffle = s.shuffle();
  plan.seed = s.seed();
  plan.auto_trigger = s.auto_trigger();
  if (s.onset_speed_mps() > 0) plan.trigger.onset_speed_mps = s.onset_speed_mps();
  if (s.offset_speed_mps() > 0) plan.trigger.offset_speed_mps = s.offset_speed_mps();
  if (auto st = recorder::validate_plan(plan); !st) return core::make_error("session_start: " + st.error().message);
  return plan;
}

}  // namespace graspd::capture
