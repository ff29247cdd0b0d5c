// Live use of the move tree: per fused frame, the chosen tag (with hysteresis so near-equal tags do not
// flicker), its handshape, and a handshape blended toward it over a configurable time. Pure: time is an argument.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/time.hpp"
#include "matcher/blend.hpp"
#include "matcher/move_tree.hpp"

namespace graspd::matcher {

struct LiveParams {
  double threshold = -1.0;                 // arm threshold τ; < 0: the tree's default
  core::Nanos blend_time_ns = 150'000'000; // 95% of a change of handshape is covered in this time
  double switch_margin = 0.05;             // a new tag must be nearer than the current one by this arm distance
                                           // (paper only; blend follows its clip by BlendParams::follow_margin)
  std::optional<MatchMethod> method;       // none: the tree's (TreeParams::method)
};

struct LiveInput {
  ArmComponents arm;       // this frame's components (arm_components_live for the velocity)
  core::Vec3 effector_m;   // the wrist
  ObjectBox object;        // the current object's box
  core::Nanos time_ns = 0; // the glove sample's host time
};

struct Prediction {
  bool valid = false;        // false for an empty tree, or when the chosen tag's handshape could not be read
  std::string error;         // why the chosen tag's handshape could not be read (valid is false)
  std::uint32_t tag = 0;     // index in the tree
  std::string clip;
  std::int64_t frame = 0;
  Handshape handshape;       // the chosen tag's (blend: the weighted mean of C2's hands)
  Handshape blended;         // moving toward it
  double cf = 0.0;           // cf of `handshape` as the tags recorded it (blend: their weighted mean)
  MatchMethod method = MatchMethod::paper;  // the method that answered
  std::uint32_t blended_tags = 1;           // tags in `handshape`
  // The tags in `handshape` and their weights (summing to 1): the chosen tag alone for the paper's rule.
  std::vector<std::pair<std::uint32_t, double>> served_tags;
  Zone zone = Zone::far;
  double distance = 0.0;     // arm distance of the chosen tag to this frame
  bool fallback = false;
  bool switched = false;     // the choice changed at this frame
  std::string tree_version;
  core::Nanos time_ns = 0;   // the input's time (latency = now − time_ns)
};

class LiveMatcher {
 public:
  LiveMatcher(std::shared_ptr<const MoveTree> tree, LiveParams params = {});
  Prediction update(const LiveInput& in);
  void reset();  // forget the current choice and the blend (e.g. a new trial)
  const LiveParams& params() const { return params_; }

 private:
  // The current tag is kept while it stays in C2 and no tag is nearer by more than the margin.
  bool keep_current(const ArmFeature& f, const MatchAnswer& best, Zone zone, double tau, double* distance) const;
  Prediction update_blend(const LiveInput& in, const ArmFeature& f, Prediction p);
  void blend_toward(const Handshape& target, core::Nanos time_ns, bool first);

  std::shared_ptr<const MoveTree> tree_;
  LiveParams params_;
  std::string version_;
  std::optional<std::uint32_t> current_;
  std::optional<core::Nanos> last_time_;
  CriticalBlend angles_;
  CriticalBlend keypoints_;
  bool keypoints_live_ = false;
  std::optional<std::uint32_t> hand_of_;  // the tag whose handshape hand_ holds (kept while the choice is kept)
  Handshape hand_;
  MatchMethod method_ = MatchMethod::paper;
  std::optional<core::Vec3> last_effector_;  // blend: the previous input's effector and time (approach speed)
  core::Nanos last_effector_ns_ = 0;
  std::vector<MoveTree::Neighbour> neighbours_;  // blend: scratch
  struct Scored {
    std::uint32_t index;
    double arm, score;
  };
  std::vector<Scored> scored_;
  std::uint32_t held_ = 0;  // blend: updates the current tag has been kept
  static constexpr std::uint32_t kHoldUpdates = 20;  // 0.2 s at 100 Hz: about two tag intervals
  // blend: the handshapes of recently served tags (C2 changes a tag or two a frame, so most reads hit), oldest first
  std::vector<std::pair<std::uint32_t, std::vector<double>>> hand_cache_;
  static constexpr std::size_t kHandCache = 64;
  const std::vector<double>* cached_hand(std::uint32_t index, std::string* error);
};

}  // namespace graspd::matcher
