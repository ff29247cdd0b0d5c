// Leave-one-out evaluation of the live matcher (issue 5 "Is it any good?"): for each held-out trial, a tree from
// the other clips (or the other subjects' clips), the live matcher following the held-out arm motion, and its
// blended handshape against the recorded one, beside the two baselines of matcher/baseline.hpp on the same frames.
// Pure: clips come in as values; no files, no clock.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/hand_model.hpp"
#include "core/result.hpp"
#include "core/time.hpp"
#include "matcher/live_matcher.hpp"
#include "matcher/move_tree.hpp"

namespace graspd::matcher {

// One recorded (fused) frame.
struct EvalFrame {
  core::Nanos t_ns = 0;
  bool stale = false;  // no arm state: neither tagged nor scored (the daemon predicts nothing for it)
  ArmPositions arm;    // lab-frame shoulder, elbow, wrist (the wrist is the effector)
  std::optional<ArmComponents> components;  // given directly by a source without positions (then used instead)
  std::array<core::Vec3, kKeypoints> keypoints_m{};  // recorded 5 fingertips then 3 palm points, lab frame
  std::vector<double> angles_rad;                    // the glove's joint angles, sensor order
  double cf = 0.0;
  bool has_keypoints = true;                         // an imported frame may come without
};

// The 5 fingertips in the frame of the 3 palm keypoints (origin their centroid, x from the first to the second,
// z normal to their plane): a hand's shape with its position and orientation taken out. Metres.
std::array<core::Vec3, 5> palm_fingertips(const std::array<core::Vec3, kKeypoints>& k);

struct EvalClip {
  std::string id;       // the clip (trial) id, unique in the data set: the tags' clip
  std::string subject;  // subject id: the unit of holdout=subject
  ObjectBox object;     // the clip header's object box and grasp margin (the zones and distance-only use it grown)
  std::string object_name;  // the clip header's object name (the report's per-object rows); may be empty
  std::vector<EvalFrame> frames;  // time order
};

// The hand of one subject: its model (calibration, hand length) and side. Without a model (data imported from
// another system, whose hand angles are not the glove's), fingertip errors are not scored and the cf error is that
// of the cf each method predicts (the recorded cf of the tags it used).
struct EvalSubject {
  std::optional<core::HandModel> model;
  core::Hand hand = core::Hand::right;
};
using EvalSubjects = std::map<std::string, EvalSubject, std::less<>>;

// trial: one clip (a recorded sequence) out; sequence: the same, for imported frames; subject: one subject's
// clips out; object: one object's clips out.
enum class Holdout { trial, subject, sequence, object };
std::string_view holdout_name(Holdout h);
std::optional<Holdout> holdout_from_name(std::string_view name);

struct EvalOptions {
  Holdout holdout = Holdout::trial;
  std::uint32_t interval = 10;     // frames between tags of the training clips
  TreeParams tree;                 // bands, zones, weights, default threshold (interval is set from the above)
  LiveParams live;                 // threshold, blend time, switch margin: as graspd runs it
  double baseline_fraction = 0.1;  // share of training tags that defines baseline (b)'s open and closed hands
};

// move_tree: the paper's rule (MatchMethod::paper); blend: MatchMethod::blend; nearest: the nearest tag on the arm
// feature; distance: open/closed hands by distance; mean: the training tags' mean hand, whatever the query;
// oracle: the training tag whose hand is nearest the recorded one (a lower bound no method can pass).
enum class Method { move_tree = 0, nearest = 1, distance = 2, blend = 3, mean = 4, oracle = 5 };
inline constexpr int kMethodCount = 6;
std::string_view method_name(Method m);  // move-tree | nearest-neighbour | distance-only | blend | mean-hand | oracle
bool has_choice(Method m);               // it chooses a tag through the live matcher (flicker applies)

// How the move tree's query reached its answer at a frame (the paper query): the main path (C1 = the tags within
// τ, C2 = those in the zone's band), or a fallback. No tag within τ is the same event for both trees, as C1 does not
// depend on the bands: it is nearest-neighbour's fallback.
enum class Path { main = 0, no_tag_within_tau = 1, band_empty = 2 };
inline constexpr int kPathCount = 3;
std::string_view path_name(Path p);  // main | no-tag-within-tau | cf-band-empty

// Whether the zone's cf band disagreed with plain nearest-neighbour at the frame: the tag nearest-neighbour chose
// lies in the band of the recorded zone (the band changes nothing there) or outside it (the band overrides it).
enum class BandCall { nearest_in_band = 0, nearest_outside_band = 1 };
inline constexpr int kBandCallCount = 2;
std::string_view band_call_name(BandCall b);  // nn-in-band | nn-outside-band

// Frame-by-frame means over the scored frames.
struct Metrics {
  std::size_t frames = 0;
  double joint_angle_deg = 0.0;  // mean over frames of the mean |predicted − recorded| over the glove's joints
  double fingertip_mm = 0.0;     // mean over frames of the mean distance over the 5 fingertips
  double cf_error = 0.0;         // mean |cf(predicted) − recorded cf|
  double seconds = 0.0;          // time covered by the scored frames
  std::size_t changes = 0;       // frames where the chosen tag (clip, frame) changed
  std::optional<double> flicker_per_s;  // changes / seconds; none for a method without a chosen tag
  std::size_t clip_changes = 0;         // frames where the chosen tag's clip changed (next tag of a clip is none)
  std::optional<double> clip_flicker_per_s;  // clip_changes / seconds; none for a method without a chosen tag
  std::size_t fallback_frames = 0;      // frames answered by a fallback (either kind)
  std::size_t no_tag_within_tau_frames = 0;  // of those, frames with no tag within τ (C1 = all tags)
  std::size_t fingertip_frames = 0;     // frames with a fingertip error (a subject with a hand model)
  // Mean jerk (|third difference| / dt³ of the angles, mean over joints, rad/s³) over the frames that end four
  // consecutive scored frames: of the hand the method serves (blended), and of the recorded hand on those frames.
  std::size_t jerk_frames = 0;
  double jerk_rad_s3 = 0.0;
  double recorded_jerk_rad_s3 = 0.0;
};

struct MethodReport {
  Method method = Method::move_tree;
  Metrics all;
  std::array<Metrics, kZoneCount> zones;  // by the recorded frame's zone (far, near, inside)
  std::array<Metrics, kPathCount> paths;  // by the move tree's path at the frame (the same frames for every method)
  std::array<Metrics, kBandCallCount> band_calls;  // by BandCall at the frame (the same frames for every method)
};

// The methods on the clips of one object (by the clip header's object name).
struct ObjectReport {
  std::string object;
  std::size_t clips = 0;
  std::array<Metrics, kMethodCount> methods;
};

struct EvalReport {
  Holdout holdout = Holdout::trial;
  std::size_t clips = 0, subjects = 0, folds = 0;
  std::size_t frames = 0, unscored_frames = 0;  // scored; stale (not scored)
  double training_tags_mean = 0.0;              // tags per fold's tree
  double wrist_fit_rms_max_m = 0.0;             // worst residual of the recorded wrist pose fit (eval_pose.hpp)
  std::array<MethodReport, kMethodCount> methods;
  std::vector<ObjectReport> objects;  // object name order
};

// A fold: the clips held out together and the clips their tree is built from (indices into the clip list).
struct Fold {
  std::vector<std::size_t> held_out;
  std::vector<std::size_t> training;
};
// holdout=trial: one fold per clip, training = every other clip. holdout=subject: one fold per subject (subject id
// order), held out = its clips, training = the other subjects' clips.
std::vector<Fold> make_folds(std::span<const EvalClip> clips, Holdout holdout);

// The training tags of a fold (every `interval` frames whose frame and next frame are not stale, as `tree build`
// tags clips, with their context) and each tag's effector-to-box distance (for baseline b).
std::vector<Tag> fold_tags(std::span<const EvalClip> clips, const Fold& fold, std::uint32_t interval,
                           std::vector<double>* distance_m = nullptr);

// The per-frame errors of one predicted handshape against a recorded frame.
struct FrameError {
  double joint_angle_deg = 0.0;
  std::optional<double> fingertip_mm;  // with the subject's hand model only
  double cf_error = 0.0;
};
// `wrist` is the recorded frame's fitted wrist (fit_recorded_wrist): the predicted angles are placed there through
// the subject's hand model. When the subject has no model, `predicted_cf` is the cf error's prediction and, when
// given, `predicted_palm_tips` (palm_fingertips of the tags the method served, weighted) against the recorded
// frame's palm_fingertips makes the fingertip error.
FrameError frame_error(std::span<const double> predicted_rad, const EvalFrame& recorded, const EvalSubject& subject,
                       const core::WristFrame& wrist, double predicted_cf = 0.0,
                       const std::optional<std::array<core::Vec3, 5>>& predicted_palm_tips = std::nullopt);

// Errors: fewer than two clips, or than two subjects for holdout=subject; a clip whose subject is not in
// `subjects`; a tree that does not build (naming the fold).
core::Result<EvalReport> evaluate(std::span<const EvalClip> clips, const EvalSubjects& subjects,
                                  const EvalOptions& options, const ProgressFn& progress = {});

}  // namespace graspd::matcher
