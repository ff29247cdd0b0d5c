// FusedFrame ↔ ClipFrame (see clip_frame.hpp).
#include "recorder/clip_frame.hpp"

#include <algorithm>

namespace graspd::recorder {
namespace {

void add(google::protobuf::RepeatedField<double>* out, const core::Vec3& v) {
  out->Add(v.x);
  out->Add(v.y);
  out->Add(v.z);
}

// The i-th x,y,z triple of a flat array, or 0 when it holds fewer.
core::Vec3 point(const google::protobuf::RepeatedField<double>& v, int i) {
  if (v.size() < 3 * i + 3) return {};
  return {v[3 * i], v[3 * i + 1], v[3 * i + 2]};
}

}  // namespace

v1::ClipFrame to_clip_frame(const fusion::FusedFrame& f, std::size_t sensors) {
  v1::ClipFrame c;
  c.set_t_ns(f.t_ns);
  add(c.mutable_shoulder(), f.shoulder);
  add(c.mutable_elbow(), f.elbow);
  add(c.mutable_wrist(), f.wrist);
  for (const core::Vec3& p : f.fingertips) add(c.mutable_fingertips(), p);
  for (const core::Vec3& p : f.palm) add(c.mutable_palm(), p);
  for (std::size_t i = 0; i < sensors && i < f.hand_rad.size(); ++i) c.add_hand_rad(f.hand_rad[i]);
  c.set_cf(f.cf);
  c.set_stale(f.stale);
  return c;
}

fusion::FusedFrame from_clip_frame(const v1::ClipFrame& c) {
  fusion::FusedFrame f;
  f.t_ns = c.t_ns();
  f.arrival_ns = c.t_ns();
  f.stale = c.stale();
  f.shoulder = point(c.shoulder(), 0);
  f.elbow = point(c.elbow(), 0);
  f.wrist = point(c.wrist(), 0);
  for (std::size_t i = 0; i < f.fingertips.size(); ++i) f.fingertips[i] = point(c.fingertips(), static_cast<int>(i));
  for (std::size_t i = 0; i < f.palm.size(); ++i) f.palm[i] = point(c.palm(), static_cast<int>(i));
  const std::size_t n = std::min(f.hand_rad.size(), static_cast<std::size_t>(c.hand_rad_size()));
  for (std::size_t i = 0; i < n; ++i) f.hand_rad[i] = c.hand_rad(static_cast<int>(i));
  f.cf = c.cf();
  return f;
}

}  // namespace graspd::recorder
