// The evaluation (matcher/eval.hpp, eval_pose.hpp): the wrist fit, the per-frame metrics on hand-made frames with
// known answers, flicker, and leave-one-out folds that never let the held-out clip (or subject) into the tree.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "core/hand_model.hpp"
#include "core/rotation.hpp"
#include "core/subject.hpp"
#include "matcher/eval.hpp"
#include "matcher/eval_pose.hpp"

namespace graspd::matcher {
namespace {

EvalSubject fixture_subject() {
  auto s = core::load_subject(std::string(GRASPD_SOURCE_DIR) + "/tests/fixtures/subjects/S01.toml");
  EXPECT_TRUE(s.ok()) << s.error().message;
  auto m = core::HandModel::create(*s);
  EXPECT_TRUE(m.ok()) << m.error().message;
  return EvalSubject{*m, s->hand};
}

// A wrist frame turned by `deg` about Z from the null pose (mirrored for a left hand), at `origin`.
core::WristFrame turned_frame(const core::Vec3& origin, double deg = 30.0, core::Hand hand = core::Hand::right) {
  const double c = std::cos(core::deg_to_rad(deg)), s = std::sin(core::deg_to_rad(deg));
  core::WristFrame f;
  f.origin = origin;
  f.radial = {s, -c, 0};
  f.palmar = {-c, -s, 0};
  f.distal = {0, 0, -1};
  if (hand == core::Hand::left) f.radial = -f.radial;
  return f;
}

std::array<core::Vec3, kKeypoints> keypoints_at(const std::vector<double>& angles, double hand_m,
                                                const core::WristFrame& frame) {
  const core::HandKeypoints k = core::hand_keypoints(core::expand_to_22(angles), hand_m, frame);
  std::array<core::Vec3, kKeypoints> out;
  for (int i = 0; i < 5; ++i) out[i] = k.fingertips[i];
  for (int i = 0; i < 3; ++i) out[5 + i] = k.palm[i];
  return out;
}

// `n` frames 10 ms apart; the wrist at wrist(i), shoulder and elbow fixed; every joint at `angle_rad`.
EvalClip make_clip(const std::string& id, const std::string& subject, int n, double angle_rad, double cf,
                   const std::function<core::Vec3(int)>& wrist, double hand_m) {
  EvalClip c;
  c.id = id;
  c.subject = subject;
  c.object = {{5.0, 5.0, 0.0}, {0.1, 0.1, 0.1}};  // far from every wrist: the far zone throughout
  for (int i = 0; i < n; ++i) {
    EvalFrame f;
    f.t_ns = 1'000'000'000 + static_cast<core::Nanos>(i) * 10'000'000;
    f.arm = {{0.0, 0.0, 1.4}, {0.05, -0.1, 1.15}, wrist(i)};
    f.angles_rad.assign(22, angle_rad);
    f.cf = cf;
    f.keypoints_m = keypoints_at(f.angles_rad, hand_m, turned_frame(f.arm.wrist_m));
    c.frames.push_back(std::move(f));
  }
  return c;
}

// 1 mm a frame along +x.
core::Vec3 reach_x(int i) { return {0.10 + 0.001 * i, -0.30, 1.00}; }

// 1 mm a frame along +x for frames 0..10, then along +y.
core::Vec3 reach_then_turn(int i) {
  return i <= 10 ? core::Vec3{0.10 + 0.001 * i, -0.30, 1.00} : core::Vec3{0.11, -0.30 + 0.001 * (i - 10), 1.00};
}

const double kHalfRadDeg = core::rad_to_deg(0.5);

TEST(EvalPose, FitRecoversAKnownWristFrameOfARightAndALeftHand) {
  const std::vector<double> angles = {0.3, 0.2, 0.1, 0.2, 0.5, 0.6, 0.4, 0.4, 0.7, 0.5, 0.1,
                                      0.3, 0.8, 0.5, 0.1, 0.2, 0.9, 0.6, 0.1, 0.2, 0.3, -0.1};
  for (core::Hand hand : {core::Hand::right, core::Hand::left}) {
    const core::WristFrame truth = turned_frame({0.3, -0.4, 1.1}, 40.0, hand);
    const FittedWrist fit = fit_recorded_wrist(angles, keypoints_at(angles, 0.19, truth), 0.19, hand);
    EXPECT_LT(fit.rms_m, 1e-9);
    for (auto [a, b] : {std::pair{fit.frame.origin, truth.origin}, std::pair{fit.frame.radial, truth.radial},
                        std::pair{fit.frame.palmar, truth.palmar}, std::pair{fit.frame.distal, truth.distal}}) {
      EXPECT_NEAR(core::distance(a, b), 0.0, 1e-9) << (hand == core::Hand::left ? "left" : "right");
    }
  }
}

TEST(EvalMetrics, JointAngleErrorIsTheMeanAbsoluteDifferenceInDegrees) {
  const EvalSubject subject = fixture_subject();
  EvalFrame rec;
  rec.angles_rad.assign(22, 0.0);
  rec.keypoints_m = keypoints_at(rec.angles_rad, subject.model->hand_m(), turned_frame({0.2, -0.3, 1.0}));
  std::vector<double> pred(22, 0.1);
  pred[4] = -0.2;
  pred[7] = -0.2;
  const FrameError e = frame_error(pred, rec, subject, turned_frame({0.2, -0.3, 1.0}));
  EXPECT_NEAR(e.joint_angle_deg, core::rad_to_deg((20 * 0.1 + 2 * 0.2) / 22.0), 1e-9);
}

TEST(EvalMetrics, FingertipErrorOfAWristPitchIsTheChordOfEachTipsSwing) {
  // Wrist pitch turns the whole hand about the wrist's radial axis: each tip moves along a chord 2·r·sin(θ/2),
  // r its distance from that axis. The recorded hand is placed at a turned frame; the fit must find it.
  const EvalSubject subject = fixture_subject();
  const double h = subject.model->hand_m();
  const core::WristFrame frame = turned_frame({0.2, -0.3, 1.0});
  EvalFrame rec;
  rec.angles_rad.assign(22, 0.0);
  rec.keypoints_m = keypoints_at(rec.angles_rad, h, frame);
  const double theta = 0.3;
  std::vector<double> pred = rec.angles_rad;
  pred[static_cast<std::size_t>(core::HandSensor::wrist_pitch)] = theta;
  const FittedWrist fit = fit_recorded_wrist(rec.angles_rad, rec.keypoints_m, h, subject.hand);
  const FrameError e = frame_error(pred, rec, subject, fit.frame);
  const core::HandKeypoints local = core::hand_keypoints_local(core::expand_to_22(rec.angles_rad), h);
  double expected = 0.0;
  for (const core::Vec3& tip : local.fingertips) expected += 2.0 * std::hypot(tip.y, tip.z) * std::sin(theta / 2);
  EXPECT_NEAR(*e.fingertip_mm, 1000.0 * expected / 5.0, 1e-6);
  EXPECT_GT(e.fingertip_mm, 10.0);
}

TEST(EvalMetrics, CfErrorComparesTheModelsCfOfThePredictionWithTheRecordedCf) {
  auto s = core::load_subject(std::string(GRASPD_SOURCE_DIR) + "/tests/fixtures/subjects/S01.toml");
  ASSERT_TRUE(s.ok());
  const EvalSubject subject = fixture_subject();
  const core::Handshape fist = subject.model->handshape(std::span<const double>(s->glove.fist_raw));
  const core::Handshape flat = subject.model->handshape(std::span<const double>(s->glove.flat_raw));
  EvalFrame rec;
  rec.angles_rad.assign(flat.begin(), flat.end());
  rec.cf = 0.75;
  rec.keypoints_m = keypoints_at(rec.angles_rad, subject.model->hand_m(), turned_frame({0, 0, 1}));
  EXPECT_NEAR(frame_error(std::vector<double>(fist.begin(), fist.end()), rec, subject, {}).cf_error, 0.75, 1e-9);
  EXPECT_NEAR(frame_error(std::vector<double>(flat.begin(), flat.end()), rec, subject, {}).cf_error, 0.25, 1e-9);
}

TEST(EvalFolds, TrialHoldoutTrainsOnEveryOtherClipAndSubjectHoldoutOnOtherSubjectsOnly) {
  const double h = fixture_subject().model->hand_m();
  std::vector<EvalClip> clips = {make_clip("S1-a", "S1", 30, 0.0, 0.8, reach_x, h),
                                 make_clip("S1-b", "S1", 30, 0.0, 0.8, reach_x, h),
                                 make_clip("S2-a", "S2", 30, 0.0, 0.8, reach_x, h)};
  const auto trial = make_folds(clips, Holdout::trial);
  ASSERT_EQ(trial.size(), 3u);
  for (const Fold& f : trial) {
    ASSERT_EQ(f.held_out.size(), 1u);
    EXPECT_EQ(f.training.size(), 2u);
    for (const Tag& t : fold_tags(clips, f, 10)) EXPECT_NE(t.clip, clips[f.held_out[0]].id);
  }
  const auto subject = make_folds(clips, Holdout::subject);
  ASSERT_EQ(subject.size(), 2u);
  for (const Fold& f : subject) {
    const std::string held = clips[f.held_out[0]].subject;
    for (std::size_t c : f.held_out) EXPECT_EQ(clips[c].subject, held);
    const auto tags = fold_tags(clips, f, 10);
    EXPECT_FALSE(tags.empty());
    for (const Tag& t : tags) EXPECT_NE(t.clip.substr(0, 2), held) << t.clip;
  }
}

TEST(EvalLeaveOneOut, TheHeldOutClipNeverAnswersItself) {
  // Two clips with the same arm motion and different hands. If the held-out clip were in its tree, it would tie
  // with the other clip and win the tie for "A" (lowest clip id): A's error would be 0 and the mean half of this.
  const EvalSubjects subjects = {{"S1", fixture_subject()}};
  const double h = subjects.at("S1").model->hand_m();
  std::vector<EvalClip> clips = {make_clip("A", "S1", 40, 0.5, 0.8, reach_x, h),
                                 make_clip("B", "S1", 40, 0.0, 0.8, reach_x, h)};
  auto r = evaluate(clips, subjects, EvalOptions{});
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->folds, 2u);
  EXPECT_EQ(r->frames, 80u);
  for (Method m : {Method::move_tree, Method::nearest, Method::distance}) {
    const Metrics& all = r->methods[static_cast<int>(m)].all;
    EXPECT_NEAR(all.joint_angle_deg, kHalfRadDeg, 1e-9) << method_name(m);
    EXPECT_EQ(all.frames, 80u);
  }
  EXPECT_EQ(r->methods[static_cast<int>(Method::move_tree)].zones[static_cast<int>(Zone::far)].frames, 80u);
  EXPECT_LT(r->wrist_fit_rms_max_m, 1e-9);
}

TEST(EvalLeaveOneOut, SubjectHoldoutNeverTrainsOnTheHeldOutSubjectsOtherTrials) {
  // Same arm motion everywhere, S1's hand 0.5 rad from S2's. With subject holdout only the other subject may
  // answer: every frame is 0.5 rad off. With trial holdout S1-a's tree holds S1-b, which wins the tie by clip id
  // (error 0), and S2's trees hold S1's clips, which win too (0.5 rad): half of that on average.
  const EvalSubjects subjects = {{"S1", fixture_subject()}, {"S2", fixture_subject()}};
  const double h = subjects.at("S1").model->hand_m();
  std::vector<EvalClip> clips = {make_clip("S1-a", "S1", 30, 0.5, 0.8, reach_x, h),
                                 make_clip("S1-b", "S1", 30, 0.5, 0.8, reach_x, h),
                                 make_clip("S2-a", "S2", 30, 0.0, 0.8, reach_x, h),
                                 make_clip("S2-b", "S2", 30, 0.0, 0.8, reach_x, h)};
  EvalOptions o;
  o.holdout = Holdout::subject;
  auto by_subject = evaluate(clips, subjects, o);
  ASSERT_TRUE(by_subject.ok()) << by_subject.error().message;
  EXPECT_EQ(by_subject->folds, 2u);
  EXPECT_NEAR(by_subject->methods[0].all.joint_angle_deg, kHalfRadDeg, 1e-9);
  o.holdout = Holdout::trial;
  auto by_trial = evaluate(clips, subjects, o);
  ASSERT_TRUE(by_trial.ok());
  EXPECT_NEAR(by_trial->methods[0].all.joint_angle_deg, kHalfRadDeg / 2, 1e-9);
}

TEST(EvalLeaveOneOut, FlickerCountsChangesOfTheChosenTagPerSecond) {
  // Both clips reach along +x then turn to +y at frame 10: tags at frames 0 and 10; the live matcher holds tag 0
  // through frame 10 and switches once at frame 11. 20 frames 10 ms apart: 0.19 s a clip, one change each.
  const EvalSubjects subjects = {{"S1", fixture_subject()}};
  const double h = subjects.at("S1").model->hand_m();
  std::vector<EvalClip> clips = {make_clip("A", "S1", 20, 0.2, 0.8, reach_then_turn, h),
                                 make_clip("B", "S1", 20, 0.2, 0.8, reach_then_turn, h)};
  auto r = evaluate(clips, subjects, EvalOptions{});
  ASSERT_TRUE(r.ok()) << r.error().message;
  const Metrics& tree = r->methods[static_cast<int>(Method::move_tree)].all;
  EXPECT_EQ(tree.changes, 2u);
  EXPECT_NEAR(tree.seconds, 0.38, 1e-12);
  ASSERT_TRUE(tree.flicker_per_s.has_value());
  EXPECT_NEAR(*tree.flicker_per_s, 2.0 / 0.38, 1e-9);
  EXPECT_NEAR(tree.joint_angle_deg, 0.0, 1e-9);  // same hand everywhere: nothing to get wrong
  EXPECT_FALSE(r->methods[static_cast<int>(Method::distance)].all.flicker_per_s.has_value());
}

TEST(EvalLeaveOneOut, StaleFramesAreNeitherTaggedNorScored) {
  const EvalSubjects subjects = {{"S1", fixture_subject()}};
  const double h = subjects.at("S1").model->hand_m();
  std::vector<EvalClip> clips = {make_clip("A", "S1", 30, 0.0, 0.8, reach_x, h),
                                 make_clip("B", "S1", 30, 0.0, 0.8, reach_x, h)};
  clips[0].frames[5].stale = true;
  clips[1].frames[10].stale = true;  // B's tag at frame 10 goes
  const Fold hold_a{{0}, {1}};
  EXPECT_EQ(fold_tags(clips, hold_a, 10).size(), 2u);  // frames 0 and 20 (29 has no next frame)
  auto r = evaluate(clips, subjects, EvalOptions{});
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->frames, 58u);
  EXPECT_EQ(r->unscored_frames, 2u);
}

TEST(EvalLeaveOneOut, RefusesTooFewClipsSubjectsOrAMissingHandModel) {
  const EvalSubjects subjects = {{"S1", fixture_subject()}};
  const double h = subjects.at("S1").model->hand_m();
  std::vector<EvalClip> one = {make_clip("A", "S1", 20, 0.0, 0.8, reach_x, h)};
  EXPECT_FALSE(evaluate(one, subjects, EvalOptions{}).ok());
  std::vector<EvalClip> two = {one[0], make_clip("B", "S1", 20, 0.0, 0.8, reach_x, h)};
  EvalOptions o;
  o.holdout = Holdout::subject;
  auto r = evaluate(two, subjects, o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("two subjects"), std::string::npos) << r.error().message;
  two[1].subject = "S9";
  auto missing = evaluate(two, subjects, EvalOptions{});
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("S9"), std::string::npos) << missing.error().message;
}

}  // namespace
}  // namespace graspd::matcher
