// The session recorder's read side: v1::SessionStatus, the manifest, the current trial.
#include "recorder/session.hpp"
#include "recorder/session_impl.hpp"

namespace graspd::recorder {

v1::SessionStatus SessionRecorder::status() const {
  std::lock_guard lock(mutex_);
  const Impl& s = *impl_;
  v1::SessionStatus st;
  st.set_active(s.state == "active");
  st.set_session_id(s.manifest.session_id);
  st.set_subject(s.plan.subject.id);
  st.set_object(s.plan.object.name);
  st.set_object_margin_m(s.plan.object.margin_m);
  if (s.cursor) {
    const PlannedTrial& t = s.trials[*s.cursor];
    st.set_angle_deg(t.angle_deg);
    st.set_attempt(t.attempt);
    st.set_trial_id(t.trial_id);
  }
  st.set_trial_running(s.take.has_value());
  st.set_clips_done(s.clips_done());
  st.set_clips_total(static_cast<std::uint32_t>(s.trials.size()));
  st.set_session_dir(s.dir);
  st.set_auto_trigger(s.plan.auto_trigger);
  if (s.last) {
    st.set_last_trial_id(s.trials[*s.last].trial_id);
    st.set_last_trial_status(s.last_status.empty() ? s.manifest.trials[*s.last].status : s.last_status);
  }
  st.set_last_message(s.last_message);
  return st;
}

SessionManifest SessionRecorder::manifest() const {
  std::lock_guard lock(mutex_);
  SessionManifest m = impl_->manifest;
  m.state = impl_->state;
  return m;
}

bool SessionRecorder::active() const {
  std::lock_guard lock(mutex_);
  return impl_->state == "active";
}

bool SessionRecorder::trial_running() const {
  std::lock_guard lock(mutex_);
  return impl_->take.has_value();
}

std::string SessionRecorder::session_dir() const {
  std::lock_guard lock(mutex_);
  return impl_->dir;
}

std::optional<PlannedTrial> SessionRecorder::current_trial() const {
  std::lock_guard lock(mutex_);
  if (!impl_->cursor) return std::nullopt;
  return impl_->trials[*impl_->cursor];
}

}  // namespace graspd::recorder
