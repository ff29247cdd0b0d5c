// The pipeline: driver samples → Fuser → arm components → LiveMatcher (the loaded tree, the current object) →
// the server (Prediction, FusedFrame), and the ControlHandler that sets the object, loads a tree (reload without
// restart) and adds the pipeline's part of GetStatus.
//
// Arm velocity: the live matcher cannot see the next frame, so the velocity of frame i is w(i) − w(i−1) with
// i−1 the fused frame published just before it (matcher::arm_components_live). After a stale frame, or for
// the first frame, the velocity is zero. A client that records the published fused frames can therefore build
// the very queries the daemon asked (fused_frame_query below) and run `graspctl match` on them.
// Live frames are fused at once on the glove's thread (FusionPolicy: the live fuser's max_delay_ns, default 0) so
// the prediction follows the glove sample with the least delay; stale frames (no arm state) give no prediction.
// Recorded frames come from a second fuser that waits for the arm (FusionPolicy::recorded_delay_ns), run only
// while a frame observer (the recording host) is set, after the live frame and its prediction are out. A frame's
// prediction is published before the frame itself (Prediction.t_ns names the frame), and the server skips any
// stream no client subscribes to, so a predictions-only load pays for neither serialising nor fanning out frames.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "core/result.hpp"
#include "core/samples.hpp"
#include "core/subject.hpp"
#include "capture/fusion_policy.hpp"
#include "capture/interfaces.hpp"
#include "fusion/fuser.hpp"
#include "matcher/live_matcher.hpp"
#include "matcher/move_tree.hpp"

namespace graspd::capture {

struct PipelineOptions {
  FusionPolicy fusion;       // the live and the recorded fusers' options
  matcher::LiveParams live;  // threshold, blend time, switch margin (a negative margin turns hysteresis off)
};

struct PipelineStats {
  std::uint64_t glove_samples = 0;
  std::uint64_t exo_samples = 0;
  std::uint64_t frames = 0;
  std::uint64_t stale_frames = 0;
  std::uint64_t predictions = 0;
};

// The arm positions of a published fused frame (lab frame, metres).
matcher::ArmPositions arm_positions(const graspd::v1::FusedFrame& frame);
// The match query the daemon asks for `frame`, given the fused frame published just before it (or none).
matcher::MatchQuery fused_frame_query(const graspd::v1::FusedFrame* previous, const graspd::v1::FusedFrame& frame,
                                      const matcher::ObjectBox& object);

class Pipeline final : public ControlHandler {
 public:
  static core::Result<std::unique_ptr<Pipeline>> create(EventSink& sink, const core::Subject& subject,
                                                        PipelineOptions options = {});

  const FusionPolicy& fusion_policy() const { return options_.fusion; }

  // Device threads (thread-safe).
  void on_glove(const core::GloveSample& sample);
  void on_exo(const core::ExoSample& sample);

  // Also reachable over the protocol (SetObject, LoadTree).
  // from_request: a path named by LoadTree, opened through the checked opener (daemon/request_files.hpp).
  core::Status load_tree(const std::string& path, bool from_request = false);
  void set_object(const std::string& name, const matcher::ObjectBox& box);

  // ControlHandler (the server's thread).
  void handle(const graspd::v1::ClientMessage& request, graspd::v1::Reply& reply) override;
  void fill_status(graspd::v1::ServerStatus& status) override;

  // Called with every recorded frame (FusionPolicy::recorded(): the arm waited for; stale ones too), in order, on
  // the device thread that fused it, after that thread's live frame and prediction are published; set before the
  // devices start (the recording host feeds the recorder from it). No observer: no recorded fusion runs.
  using FrameObserver = std::function<void(const fusion::FusedFrame& frame)>;
  void set_frame_observer(FrameObserver observer);

  PipelineStats stats() const;
  std::string tree_version() const;

 private:
  Pipeline(EventSink& sink, fusion::Fuser live, fusion::Fuser recorded, PipelineOptions options);
  void publish_frame(const fusion::FusedFrame& frame);  // with mutex_ held
  void observe_recorded(core::Nanos now_ns);             // with mutex_ held, a sample added to recorded_
  void predict(const fusion::FusedFrame& frame, const graspd::v1::FusedFrame& published);

  EventSink& sink_;
  PipelineOptions options_;
  mutable std::mutex mutex_;
  fusion::Fuser fuser_;     // live frames and predictions
  fusion::Fuser recorded_;  // recorded frames (only while frame_observer_ is set)
  std::vector<fusion::FusedFrame> ready_, recorded_ready_;
  std::optional<graspd::v1::FusedFrame> previous_;
  std::shared_ptr<const matcher::MoveTree> tree_;
  std::unique_ptr<matcher::LiveMatcher> live_;
  std::string tree_path_;
  std::optional<matcher::ObjectBox> object_;
  std::string object_name_;
  std::uint64_t sequence_ = 0;
  std::uint64_t tree_read_errors_ = 0;  // frames with no prediction because the tree file could not be read
  PipelineStats stats_;
  FrameObserver frame_observer_;
};

}  // namespace graspd::capture
