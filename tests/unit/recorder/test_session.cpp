// The session recorder's normal flow: the plan's trial ids and seeded order, one clip per take with its header,
// session.json current at every state change, events, next / redo / note / abort / quit, and auto trigger.
#include "recorder/session.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "recorder/clip_reader.hpp"
#include "tests/support/fixture_subject.hpp"
#include "tests/unit/recorder/clip_fixtures.hpp"

namespace graspd::recorder {
namespace {

using namespace testing;
constexpr core::Nanos kMs = core::kNsPerMs;

SessionPlan s01_plan() {
  SessionPlan plan;
  plan.subject = graspd::testing::load_fixture_subject("S01.toml");
  plan.object = {"cup", {0.45, 0.0, 0.95}, {0.08, 0.08, 0.12}};
  plan.session_id = "S01-cup-test";
  return plan;
}

fusion::FusedFrame frame_at(core::Nanos t_ns, double x_m) {
  fusion::FusedFrame f;
  f.t_ns = t_ns;
  f.arrival_ns = t_ns;
  f.wrist = {x_m, 0.0, 1.0};
  f.cf = 0.5;
  return f;
}

v1::RawChunk raw_at(v1::ClipDevice device, core::Nanos t_ns) {
  return raw_chunk(device, v1::RAW_DIRECTION_FROM_DEVICE, t_ns, std::string("\x53\x01\x02", 3));
}

// Feeds both devices' bytes and a frame every 10 ms over [from, to), the wrist moving at speed_mps along x.
struct Feeder {
  SessionRecorder& rec;
  double x_m = 0.3;
  void run(core::Nanos from_ns, core::Nanos to_ns, double speed_mps = 0.0) {
    for (core::Nanos t = from_ns; t < to_ns; t += 10 * kMs) {
      x_m += speed_mps * 0.010;
      rec.on_raw(raw_at(v1::CLIP_DEVICE_CYBERGLOVE, t), t);
      rec.on_raw(raw_at(v1::CLIP_DEVICE_GYPSY, t), t);
      rec.on_frame(frame_at(t, x_m), t);
    }
  }
};

ClipScan scan_file(const std::string& path) {
  auto data = read_whole_file(path);
  EXPECT_TRUE(data) << path;
  return data ? scan_clip(*data) : ClipScan{};
}

std::vector<v1::SessionEvent::Kind> kinds(const std::vector<v1::SessionEvent>& events) {
  std::vector<v1::SessionEvent::Kind> out;
  for (const auto& e : events) out.push_back(e.kind());
  return out;
}

class Session : public ::testing::Test {
 protected:
  std::string dir() const { return tmp_.file("session"); }
  SessionRecorder& make(SessionRecorderOptions options = {}) {
    rec_ = std::make_unique<SessionRecorder>(
        PosixFileSystem::instance(), [this](const v1::SessionEvent& e) { events_.push_back(e); }, options);
    return *rec_;
  }
  TempDir tmp_;
  std::unique_ptr<SessionRecorder> rec_;
  std::vector<v1::SessionEvent> events_;
};

TEST(SessionPlanTest, TrialIdsNameSubjectAngleAndAttemptAngleMajor) {
  SessionPlan plan = s01_plan();
  const auto trials = plan_trials(plan);
  ASSERT_EQ(trials.size(), 40u);
  EXPECT_EQ(trials[0].trial_id, "S01-a00-t01");
  EXPECT_EQ(trials[13].trial_id, "S01-a30-t04");
  EXPECT_EQ(trials[13].angle_deg, 30);
  EXPECT_EQ(trials[13].attempt, 4u);
  EXPECT_EQ(trials[39].trial_id, "S01-a90-t10");
}

TEST(SessionPlanTest, ShuffleIsAPermutationFixedByTheSeed) {
  SessionPlan plan = s01_plan();
  const auto ordered = plan_trials(plan);
  plan.shuffle = true;
  plan.seed = 7;
  const auto a = plan_trials(plan), b = plan_trials(plan);
  plan.seed = 8;
  const auto c = plan_trials(plan);
  auto ids = [](const std::vector<PlannedTrial>& t) {
    std::vector<std::string> out;
    for (const auto& x : t) out.push_back(x.trial_id);
    return out;
  };
  EXPECT_EQ(ids(a), ids(b));
  EXPECT_NE(ids(a), ids(ordered));
  EXPECT_NE(ids(a), ids(c));
  auto sorted = ids(a);
  std::sort(sorted.begin(), sorted.end());
  auto expected = ids(ordered);
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(sorted, expected);
}

TEST(SessionPlanTest, ValidationNamesTheField) {
  SessionPlan plan = s01_plan();
  plan.attempts = 0;
  auto st = validate_plan(plan);
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("attempts"), std::string::npos);
  plan = s01_plan();
  plan.angles_deg = {0, 30, 30};
  st = validate_plan(plan);
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("angles"), std::string::npos);
}

TEST_F(Session, TwoTrialsEachAWholeClipWithItsHeaderAndTheManifestSaysComplete) {
  SessionRecorderOptions options;
  v1::ClipDeviceInfo glove;
  glove.set_device(v1::CLIP_DEVICE_CYBERGLOVE);
  glove.set_port("/dev/pts/9");
  options.devices.push_back(glove);
  SessionRecorder& rec = make(options);
  SessionPlan plan = s01_plan();
  plan.angles_deg = {0, 30};
  plan.attempts = 1;
  ASSERT_TRUE(rec.start(plan, dir(), 0));
  Feeder feed{rec};
  feed.run(0, 200 * kMs);  // idle: not recorded
  ASSERT_TRUE(rec.start_trial(200 * kMs));
  EXPECT_EQ(load_manifest(dir())->trials[0].status, "recording");
  feed.run(200 * kMs, 1200 * kMs, 0.2);
  ASSERT_TRUE(rec.stop_trial(1200 * kMs));
  EXPECT_EQ(rec.current_trial()->trial_id, "S01-a30-t01");
  ASSERT_TRUE(rec.start_trial(1500 * kMs));
  feed.run(1500 * kMs, 2000 * kMs);
  ASSERT_TRUE(rec.stop_trial(2000 * kMs));

  const ClipScan a = scan_file(dir() + "/S01-a00-t01.clip");
  ASSERT_TRUE(a.complete());
  EXPECT_EQ(a.footer->status(), v1::CLIP_STATUS_COMPLETE);
  EXPECT_EQ(a.footer->frame_count(), 100u);
  EXPECT_EQ(a.footer->raw_count(), 200u);
  EXPECT_EQ(a.header->subject_id(), "S01");
  EXPECT_EQ(a.header->object_name(), "cup");
  EXPECT_EQ(a.header->trial_id(), "S01-a00-t01");
  EXPECT_EQ(a.header->attempt(), 1u);
  EXPECT_EQ(a.header->calibration().glove_sensors(), static_cast<int>(plan.subject.glove.sensors));
  ASSERT_EQ(a.header->devices_size(), 1);
  EXPECT_EQ(a.header->devices(0).port(), "/dev/pts/9");
  EXPECT_FALSE(a.header->software_version().empty());
  EXPECT_EQ(scan_file(dir() + "/S01-a30-t01.clip").header->angle_deg(), 30.0);

  auto m = load_manifest(dir());
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_EQ(m->state, "finished");
  ASSERT_EQ(m->trials.size(), 2u);
  for (const auto& t : m->trials) EXPECT_EQ(t.status, "complete") << t.trial_id;
  EXPECT_EQ(m->trials[0].frames, 100u);
  EXPECT_EQ(m->trials[0].duration_ns, 1000 * kMs);
  using K = v1::SessionEvent;
  EXPECT_EQ(kinds(events_), (std::vector<K::Kind>{K::SESSION_STARTED, K::TRIAL_STARTED, K::TRIAL_STOPPED,
                                                   K::TRIAL_STARTED, K::TRIAL_STOPPED, K::SESSION_FINISHED}));
  EXPECT_EQ(events_[4].clips_done(), 2u);
  EXPECT_EQ(events_[4].clips_total(), 2u);
  EXPECT_EQ(events_[2].clip(), "S01-a00-t01.clip");
}

TEST_F(Session, NextSkipsAndTheSkippedTrialComesRoundAtTheEnd) {
  SessionRecorder& rec = make();
  SessionPlan plan = s01_plan();
  plan.angles_deg = {0};
  plan.attempts = 3;
  ASSERT_TRUE(rec.start(plan, dir(), 0));
  ASSERT_TRUE(rec.next(kMs));
  EXPECT_EQ(rec.status().trial_id(), "S01-a00-t02");
  for (core::Nanos t : {10 * kMs, 20 * kMs}) {
    ASSERT_TRUE(rec.start_trial(t));
    ASSERT_TRUE(rec.stop_trial(t + 5 * kMs));
  }
  EXPECT_EQ(rec.status().trial_id(), "S01-a00-t01");
  EXPECT_TRUE(rec.active());
  EXPECT_FALSE(rec.next(30 * kMs));  // nothing else pending
}

TEST_F(Session, RedoRecordsTheLastTrialAgainAsANewClipAndKeepsTheOld) {
  SessionRecorder& rec = make();
  SessionPlan plan = s01_plan();
  plan.angles_deg = {0};
  plan.attempts = 2;
  ASSERT_TRUE(rec.start(plan, dir(), 0));
  Feeder feed{rec};
  ASSERT_TRUE(rec.start_trial(0));
  feed.run(0, 300 * kMs);
  ASSERT_TRUE(rec.stop_trial(300 * kMs));
  ASSERT_TRUE(rec.redo(400 * kMs));
  EXPECT_EQ(rec.status().trial_id(), "S01-a00-t01");
  EXPECT_EQ(load_manifest(dir())->trials[0].status, "pending");
  ASSERT_TRUE(rec.start_trial(500 * kMs));
  feed.run(500 * kMs, 700 * kMs);
  ASSERT_TRUE(rec.stop_trial(700 * kMs));
  EXPECT_TRUE(scan_file(dir() + "/S01-a00-t01.clip").complete());
  const ClipScan again = scan_file(dir() + "/S01-a00-t01-r2.clip");
  ASSERT_TRUE(again.complete());
  EXPECT_EQ(again.header->trial_id(), "S01-a00-t01");
  EXPECT_EQ(again.footer->frame_count(), 20u);
  auto m = load_manifest(dir());
  EXPECT_EQ(m->trials[0].clip, "S01-a00-t01-r2.clip");
  EXPECT_EQ(m->trials[0].status, "complete");
  EXPECT_EQ(rec.status().trial_id(), "S01-a00-t02");
  EXPECT_NE(std::find(kinds(events_).begin(), kinds(events_).end(), v1::SessionEvent::TRIAL_REDONE),
            kinds(events_).end());
}

TEST_F(Session, ANoteGoesIntoTheClipAndTheManifest) {
  SessionRecorder& rec = make();
  SessionPlan plan = s01_plan();
  plan.attempts = 1;
  ASSERT_TRUE(rec.start(plan, dir(), 0));
  ASSERT_TRUE(rec.start_trial(0));
  ASSERT_TRUE(rec.note("subject sneezed", 50 * kMs));
  ASSERT_TRUE(rec.stop_trial(100 * kMs));
  ASSERT_TRUE(rec.note("grip looked odd", 150 * kMs));
  const ClipScan c = scan_file(dir() + "/S01-a00-t01.clip");
  const bool has_note = std::any_of(c.events.begin(), c.events.end(), [](const v1::TrialEvent& e) {
    return e.kind() == v1::TRIAL_EVENT_NOTE && e.text() == "subject sneezed";
  });
  EXPECT_TRUE(has_note);
  const std::string msg = load_manifest(dir())->trials[0].message;
  EXPECT_NE(msg.find("subject sneezed"), std::string::npos);
  EXPECT_NE(msg.find("grip looked odd"), std::string::npos);
}

TEST_F(Session, AbortClosesTheRunningTakeIncompleteAndEndsTheSession) {
  SessionRecorder& rec = make();
  ASSERT_TRUE(rec.start(s01_plan(), dir(), 0));
  ASSERT_TRUE(rec.start_trial(0));
  ASSERT_TRUE(rec.abort(100 * kMs));
  EXPECT_EQ(scan_file(dir() + "/S01-a00-t01.clip").footer->status(), v1::CLIP_STATUS_INCOMPLETE);
  auto m = load_manifest(dir());
  EXPECT_EQ(m->state, "aborted");
  EXPECT_EQ(m->trials[0].status, "incomplete");
  EXPECT_FALSE(rec.start_trial(200 * kMs));
  SessionRecorder again(PosixFileSystem::instance(), nullptr);
  EXPECT_FALSE(again.resume(dir(), 0));
}

TEST_F(Session, EventHandlersMayCallBackIntoTheRecorder) {
  std::vector<std::string> seen;
  std::unique_ptr<SessionRecorder> rec;
  rec = std::make_unique<SessionRecorder>(PosixFileSystem::instance(), [&](const v1::SessionEvent&) {
    seen.push_back(rec->status().trial_id());
  });
  SessionPlan plan = s01_plan();
  plan.attempts = 1;
  ASSERT_TRUE(rec->start(plan, dir(), 0));
  ASSERT_TRUE(rec->start_trial(kMs));
  ASSERT_TRUE(rec->stop_trial(2 * kMs));
  ASSERT_EQ(seen.size(), 3u);
  EXPECT_EQ(seen[2], "S01-a30-t01");
}

TEST_F(Session, AutoTriggerRecordsFromPreRollBeforeOnsetToOffset) {
  SessionRecorder& rec = make();
  SessionPlan plan = s01_plan();
  plan.angles_deg = {0};
  plan.attempts = 2;
  plan.auto_trigger = true;
  ASSERT_TRUE(rec.start(plan, dir(), 0));
  Feeder feed{rec};
  feed.run(0, 1000 * kMs);                 // still
  feed.run(1000 * kMs, 1600 * kMs, 0.4);   // a reach
  EXPECT_TRUE(rec.trial_running());
  feed.run(1600 * kMs, 2500 * kMs);        // still again: offset after 300 ms
  EXPECT_FALSE(rec.trial_running());
  const ClipScan c = scan_file(dir() + "/S01-a00-t01.clip");
  ASSERT_TRUE(c.complete());
  // The clip starts half a second before the first fast frame (1010 ms) and ends 300 ms after the motion stops.
  EXPECT_GE(c.first_frame_ns, 500 * kMs);
  EXPECT_LE(c.first_frame_ns, 520 * kMs);
  EXPECT_GE(c.last_frame_ns, 1900 * kMs);
  EXPECT_LE(c.last_frame_ns, 1960 * kMs);
  EXPECT_EQ(load_manifest(dir())->trials[0].status, "complete");
  EXPECT_EQ(rec.status().trial_id(), "S01-a00-t02");
  EXPECT_TRUE(rec.status().auto_trigger());
}

TEST_F(Session, QuitLeavesTheSessionResumableWithTheTakeKept) {
  SessionRecorder& rec = make();
  SessionPlan plan = s01_plan();
  plan.attempts = 1;
  ASSERT_TRUE(rec.start(plan, dir(), 0));
  ASSERT_TRUE(rec.start_trial(0));
  Feeder feed{rec};
  feed.run(0, 100 * kMs);
  ASSERT_TRUE(rec.suspend(100 * kMs));
  auto m = load_manifest(dir());
  EXPECT_EQ(m->state, "suspended");
  EXPECT_EQ(m->trials[0].status, "pending");
  EXPECT_EQ(scan_file(dir() + "/S01-a00-t01.clip").footer->status(), v1::CLIP_STATUS_INCOMPLETE);
  SessionRecorder again(PosixFileSystem::instance(), nullptr);
  ASSERT_TRUE(again.resume(dir(), 200 * kMs));
  EXPECT_EQ(again.status().trial_id(), "S01-a00-t01");
  ASSERT_TRUE(again.start_trial(300 * kMs));
  ASSERT_TRUE(again.stop_trial(400 * kMs));
  EXPECT_TRUE(scan_file(dir() + "/S01-a00-t01-r2.clip").complete());
}

TEST_F(Session, OneRecorderRunsOneSessionAtATimeAndThenTheNext) {
  SessionRecorder& rec = make();
  SessionPlan plan = s01_plan();
  plan.attempts = 1;
  ASSERT_TRUE(rec.start(plan, dir(), 0));
  EXPECT_FALSE(rec.start(plan, tmp_.file("second"), kMs));  // refused while active
  ASSERT_TRUE(rec.start_trial(2 * kMs));
  ASSERT_TRUE(rec.abort(3 * kMs));
  ASSERT_TRUE(rec.start(plan, tmp_.file("second"), 4 * kMs));
  EXPECT_TRUE(rec.active());
  EXPECT_FALSE(rec.trial_running());
  EXPECT_EQ(rec.status().trial_id(), "S01-a00-t01");
  EXPECT_EQ(rec.status().last_trial_id(), "");
  EXPECT_EQ(rec.session_dir(), tmp_.file("second"));
}

}  // namespace
}  // namespace graspd::recorder
