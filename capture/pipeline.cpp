// The pipeline: fusion, arm components and the live matcher on the glove's thread; publishing to the server;
// control requests (SetObject, LoadTree) and the pipeline's status.
#include "capture/pipeline.hpp"

#include <spdlog/spdlog.h>

#include "capture/request_files.hpp"

namespace graspd::capture {

namespace v1 = graspd::v1;
using core::Nanos;

namespace {

core::Vec3 from_proto(const v1::Vec3& v) { return {v.x(), v.y(), v.z()}; }

void to_proto(const core::Vec3& p, v1::Vec3* out) {
  out->set_x(p.x);
  out->set_y(p.y);
  out->set_z(p.z);
}

void to_proto(const matcher::Handshape& h, v1::Handshape* out) {
  for (double a : h.angles_rad) out->add_angles_rad(a);
  if (h.keypoints_m) {
    for (const core::Vec3& k : *h.keypoints_m) to_proto(k, out->add_keypoints());
  }
}

v1::Zone to_proto(matcher::Zone z) {
  switch (z) {
    case matcher::Zone::far: return v1::ZONE_FAR;
    case matcher::Zone::near: return v1::ZONE_NEAR;
    case matcher::Zone::inside: return v1::ZONE_INSIDE;
  }
  return v1::ZONE_UNSPECIFIED;
}

void set_error(v1::Reply& reply, v1::ErrorCode code, const std::string& message) {
  reply.mutable_error()->set_code(code);
  reply.mutable_error()->set_message(message);
}

bool finite_box(const matcher::ObjectBox& b) {
  for (double v : {b.center_m.x, b.center_m.y, b.center_m.z, b.size_m.x, b.size_m.y, b.size_m.z}) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

}  // namespace

matcher::ArmPositions arm_positions(const v1::FusedFrame& f) {
  return {from_proto(f.shoulder()), from_proto(f.elbow()), from_proto(f.wrist())};
}

matcher::MatchQuery fused_frame_query(const v1::FusedFrame* previous, const v1::FusedFrame& frame,
                                      const matcher::ObjectBox& object) {
  const matcher::ArmPositions now = arm_positions(frame);
  const bool has_previous = previous != nullptr && !previous->stale();
  matcher::MatchQuery q;
  q.arm = matcher::arm_components_live(has_previous ? arm_positions(*previous) : now, now);
  q.effector_m = now.wrist_m;
  q.object = object;
  return q;
}

core::Result<std::unique_ptr<Pipeline>> Pipeline::create(EventSink& sink, const core::Subject& subject,
                                                         PipelineOptions options) {
  auto live = fusion::Fuser::create(subject, options.fusion.live());
  if (!live) return core::make_error("pipeline: subject " + subject.id + ": " + live.error().message);
  auto recorded = fusion::Fuser::create(subject, options.fusion.recorded());
  if (!recorded) return core::make_error("pipeline: subject " + subject.id + ": " + recorded.error().message);
  return std::unique_ptr<Pipeline>(new Pipeline(sink, std::move(*live), std::move(*recorded), options));
}

Pipeline::Pipeline(EventSink& sink, fusion::Fuser live, fusion::Fuser recorded, PipelineOptions options)
    : sink_(sink), options_(options), fuser_(std::move(live)), recorded_(std::move(recorded)) {}

void Pipeline::on_exo(const core::ExoSample& sample) {
  std::lock_guard lock(mutex_);
  ++stats_.exo_samples;
  fuser_.add_exo(sample);
  if (options_.fusion.fuser.max_delay_ns > 0) {  // frames waiting for the arm may be ready now
    ready_.clear();
    fuser_.poll(core::monotonic_now_ns(), ready_);
    for (const fusion::FusedFrame& f : ready_) publish_frame(f);
  }
  if (frame_observer_) {
    recorded_.add_exo(sample);
    observe_recorded(core::monotonic_now_ns());
  }
}

void Pipeline::on_glove(const core::GloveSample& sample) {
  std::lock_guard lock(mutex_);
  ++stats_.glove_samples;
  fuser_.add_glove(sample);
  ready_.clear();
  fuser_.poll(core::monotonic_now_ns(), ready_);
  for (const fusion::FusedFrame& f : ready_) publish_frame(f);
  if (frame_observer_) {
    recorded_.add_glove(sample);
    observe_recorded(core::monotonic_now_ns());
  }
}

void Pipeline::observe_recorded(Nanos now_ns) {
  recorded_ready_.clear();
  recorded_.poll(now_ns, recorded_ready_);
  for (const fusion::FusedFrame& f : recorded_ready_) frame_observer_(f);
}

void Pipeline::set_frame_observer(FrameObserver observer) {
  std::lock_guard lock(mutex_);
  frame_observer_ = std::move(observer);
}

void Pipeline::publish_frame(const fusion::FusedFrame& f) {
  ++stats_.frames;
  v1::FusedFrame m;
  m.set_t_ns(f.t_ns);
  m.set_stale(f.stale);
  m.set_cf(f.cf);
  for (double a : f.hand_rad) m.add_hand_rad(a);
  if (!f.stale) {
    to_proto(f.shoulder, m.mutable_shoulder());
    to_proto(f.elbow, m.mutable_elbow());
    to_proto(f.wrist, m.mutable_wrist());
    for (const core::Vec3& p : f.fingertips) to_proto(p, m.add_fingertips());
    for (const core::Vec3& p : f.palm) to_proto(p, m.add_palm());
  } else {
    ++stats_.stale_frames;
  }
  // The prediction goes out first: serialising and fanning out the frame never delays it.
  if (!f.stale) predict(f, m);
  sink_.publish(m);
  previous_ = std::move(m);
}

void Pipeline::predict(const fusion::FusedFrame& f, const v1::FusedFrame& published) {
  if (!live_ || !object_) return;
  const matcher::MatchQuery q = fused_frame_query(previous_ ? &*previous_ : nullptr, published, *object_);
  matcher::LiveInput in;
  in.arm = q.arm;
  in.effector_m = q.effector_m;
  in.object = q.object;
  in.time_ns = f.t_ns;
  const matcher::Prediction p = live_->update(in);
  if (!p.valid) {
    if (p.error.empty()) return;
    ++tree_read_errors_;
    if ((tree_read_errors_ & (tree_read_errors_ - 1)) == 0) {  // the 1st, 2nd, 4th, 8th, … time
      spdlog::error("no prediction ({} frames so far): {}", tree_read_errors_, p.error);
    }
    return;
  }
  v1::Prediction m;
  m.set_t_ns(f.t_ns);
  m.set_sequence(++sequence_);
  m.mutable_tag()->set_clip(p.clip);
  m.mutable_tag()->set_frame(static_cast<std::uint32_t>(p.frame));
  m.set_zone(to_proto(p.zone));
  m.set_distance(p.distance);
  m.set_fallback(p.fallback);
  to_proto(p.handshape, m.mutable_chosen());
  to_proto(p.blended, m.mutable_blended());
  m.set_cf(p.cf);
  m.set_tree_version(p.tree_version);
  m.set_arrival_ns(f.arrival_ns);
  m.set_latency_ns(core::monotonic_now_ns() - f.arrival_ns);
  ++stats_.predictions;
  sink_.publish(m);
}

core::Status Pipeline::load_tree(const std::string& path, bool from_request) {
  // Every section's checksum, the bulk ones too: a tree with a flipped bit would otherwise serve wrong handshapes
  // under the good tree's version. The bulk sections are hashed with pread (no resident pages): 36-39 ms for
  // a 60 MB, 100k-tag tree, VmHWM 26 MB after it (bench/RESULTS.md, 2026-12-23, machine B).
  const auto t0 = core::monotonic_now_ns();
  auto tree = from_request ? load_request_tree(path) : matcher::MoveTree::load(path, matcher::Verify::full);
  if (!tree) return core::make_error(from_request ? tree.error().message : "load tree " + path + ": " + tree.error().message);
  if (tree->empty()) return core::make_error("load tree " + path + ": the tree has no tags");
  auto shared = std::make_shared<const matcher::MoveTree>(std::move(*tree));
  auto live = std::make_unique<matcher::LiveMatcher>(shared, options_.live);
  std::lock_guard lock(mutex_);
  tree_ = std::move(shared);
  live_ = std::move(live);
  tree_path_ = path;
  spdlog::info("tree {} loaded and verified in {:.1f} ms: {} tags, version {}", path,
               static_cast<double>(core::monotonic_now_ns() - t0) / 1e6, tree_->size(), tree_->version_hex());
  return core::Ok{};
}

void Pipeline::set_object(const std::string& name, const matcher::ObjectBox& box) {
  std::lock_guard lock(mutex_);
  object_ = box;
  object_name_ = name;
  if (live_) live_->reset();
}

void Pipeline::handle(const v1::ClientMessage& request, v1::Reply& reply) {
  switch (request.body_case()) {
    case v1::ClientMessage::kSetObject: {
      const auto& s = request.set_object();
      if (!s.has_center() || !s.has_size()) {
        set_error(reply, v1::ERROR_INVALID_ARGUMENT, std::string("set_object.") + (s.has_center() ? "size" : "center") +
                                                         ": required");
        return;
      }
      const matcher::ObjectBox box{from_proto(s.center()), from_proto(s.size()), s.margin_m()};
      if (!finite_box(box) || box.size_m.x <= 0 || box.size_m.y <= 0 || box.size_m.z <= 0) {
        set_error(reply, v1::ERROR_INVALID_ARGUMENT, "set_object.size: every edge must be finite and > 0 m");
        return;
      }
      if (auto why = matcher::margin_problem(box.margin_m)) {
        set_error(reply, v1::ERROR_INVALID_ARGUMENT, "set_object.margin_m: " + std::string(*why));
        return;
      }
      set_object(s.name().empty() ? "object" : s.name(), box);
      reply.set_ok(true);
      return;
    }
    case v1::ClientMessage::kLoadTree: {
      // Loading maps the file and checks its structure (the matcher's target: <= 100 ms at 1M tags), so it is
      // done here and its outcome is the reply.
      if (request.load_tree().path().empty()) {
        set_error(reply, v1::ERROR_INVALID_ARGUMENT, "load_tree.path: required");
        return;
      }
      if (auto st = load_tree(request.load_tree().path(), true); !st) {
        set_error(reply, v1::ERROR_INVALID_ARGUMENT, st.error().message);
        return;
      }
      reply.set_ok(true);
      return;
    }
    default: {
      const auto* field = v1::ClientMessage::descriptor()->FindFieldByNumber(request.body_case());
      set_error(reply, v1::ERROR_NOT_AVAILABLE,
                std::string("'") + (field ? field->name() : "request") +
                    "': the session flow is not wired into this graspd's pipeline yet");
      return;
    }
  }
}

void Pipeline::fill_status(v1::ServerStatus& status) {
  std::lock_guard lock(mutex_);
  status.set_pipeline_running(true);
  status.set_tree_version(tree_ ? tree_->version_hex() : "");
  status.set_object_name(object_name_);
  status.set_object_margin_m(object_ ? object_->margin_m : 0.0);
}

PipelineStats Pipeline::stats() const {
  std::lock_guard lock(mutex_);
  return stats_;
}

std::string Pipeline::tree_version() const {
  std::lock_guard lock(mutex_);
  return tree_ ? tree_->version_hex() : "";
}

}  // namespace graspd::capture
