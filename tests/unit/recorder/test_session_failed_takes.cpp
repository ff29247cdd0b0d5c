// A failed take (a full disk) returns its trial to pending: the next start_trial retries that trial as a new take
// (<trial>-rN), the failed file is kept and the manifest names the file that exists; the manifest's reserve is
// held again once space allows; the take's own reason stays first in what the operator is told; the reason of an
// interrupted take comes from the caller of suspend; a resume says what it recovered.
#include <sys/mount.h>

#include <gtest/gtest.h>

#include <cerrno>
#include <cstring>

#include "recorder/session.hpp"
#include "tests/unit/recorder/clip_fixtures.hpp"
#include "tests/unit/recorder/session_fixtures.hpp"

namespace graspd::recorder {
namespace {

using namespace testing;
constexpr core::Nanos kMs = core::kNsPerMs;

SessionPlan plan_of(std::uint32_t attempts) { return session_plan_of(attempts); }
void feed(SessionRecorder& rec, core::Nanos from_ns, core::Nanos to_ns) { feed_session(rec, from_ns, to_ns); }

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(SessionFailedTakes, AFailedTakeGoesBackToPendingAndTheNextStartRetriesItNamingTheKeptFile) {
  TempDir tmp;
  FaultyFileSystem fs(300 * 1024);
  fs.full_once = true;  // someone frees space right after the take fails
  SessionRecorder rec(fs, nullptr);
  ASSERT_TRUE(rec.start(plan_of(3), tmp.path(), 0));
  ASSERT_TRUE(rec.start_trial(0));
  feed(rec, 0, 200 * kMs);
  ASSERT_TRUE(rec.stop_trial(200 * kMs));
  ASSERT_TRUE(rec.start_trial(300 * kMs));
  feed(rec, 300 * kMs, 20'000 * kMs);
  ASSERT_TRUE(fs.hit_full());
  ASSERT_FALSE(rec.trial_running());

  auto m = load_manifest(tmp.path());
  ASSERT_TRUE(m) << m.error().message;
  const ManifestTrial& t02 = m->trials[1];
  EXPECT_EQ(t02.status, "pending");
  ASSERT_FALSE(t02.clip.empty());
  EXPECT_TRUE(file_exists(tmp.file(t02.clip))) << t02.clip << " named in the manifest is not on disk";
  EXPECT_EQ(t02.clip, "S01-a00-t02.clip");  // sealed as a FAILED clip: the footer fitted after the cut
  EXPECT_TRUE(contains(t02.message, "S01-a00-t02.clip failed")) << t02.message;
  EXPECT_TRUE(contains(t02.message, "ENOSPC")) << t02.message;
  EXPECT_EQ(m->trials[2].status, "pending");
  EXPECT_EQ(rec.status().trial_id(), "S01-a00-t02");  // still current: the next start retries it
  EXPECT_EQ(rec.status().last_trial_status(), "failed");
  // The operator's redo of the failed trial changes nothing: it is current and its entry says why it failed.
  ASSERT_TRUE(rec.redo(20'500 * kMs));
  EXPECT_EQ(rec.status().trial_id(), "S01-a00-t02");
  EXPECT_TRUE(contains(rec.manifest().trials[1].message, "ENOSPC")) << rec.manifest().trials[1].message;

  ASSERT_TRUE(rec.start_trial(21'000 * kMs));
  feed(rec, 21'000 * kMs, 21'200 * kMs);
  ASSERT_TRUE(rec.stop_trial(21'200 * kMs));
  ASSERT_TRUE(rec.start_trial(22'000 * kMs));
  feed(rec, 22'000 * kMs, 22'200 * kMs);
  ASSERT_TRUE(rec.stop_trial(22'200 * kMs));
  m = load_manifest(tmp.path());
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_EQ(m->state, "finished");
  EXPECT_EQ(m->trials[1].status, "complete");
  EXPECT_EQ(m->trials[1].clip, "S01-a00-t02-r2.clip");
  EXPECT_TRUE(contains(m->trials[1].message, "earlier: take S01-a00-t02.clip failed")) << m->trials[1].message;
  EXPECT_EQ(m->trials[2].status, "complete");
  EXPECT_EQ(rec.status().clips_done(), 3u);
  EXPECT_TRUE(file_exists(tmp.file("S01-a00-t02.clip")));  // the failed take is kept
}

TEST(SessionFailedTakes, StartsWhileTheDiskStaysFullRetryTheSameTrialAndKeepTheTakesOwnReasonFirst) {
  TempDir tmp;
  FaultyFileSystem fs(300 * 1024);  // removing a file gives nothing back here: the manifest cannot be saved either
  SessionRecorder rec(fs, nullptr);
  ASSERT_TRUE(rec.start(plan_of(3), tmp.path(), 0));
  ASSERT_TRUE(rec.start_trial(0));
  feed(rec, 0, 200 * kMs);
  ASSERT_TRUE(rec.stop_trial(200 * kMs));
  ASSERT_TRUE(rec.start_trial(300 * kMs));
  feed(rec, 300 * kMs, 20'000 * kMs);
  ASSERT_FALSE(rec.trial_running());
  EXPECT_FALSE(file_exists(tmp.file("session.json.reserve")));  // given back to save the failure

  for (int k = 0; k < 2; ++k) {
    const core::Status st = rec.start_trial((21'000 + k * 1000) * kMs);
    ASSERT_FALSE(st);
    EXPECT_TRUE(contains(st.error().message, "S01-a00-t02: failed: ")) << st.error().message;
    EXPECT_TRUE(contains(st.error().message, "ENOSPC")) << st.error().message;
    const v1::SessionStatus s = rec.status();
    EXPECT_EQ(s.trial_id(), "S01-a00-t02") << "a full disk must not use up the following trials";
    EXPECT_EQ(s.last_trial_status(), "failed");
    // The take's reason first, the manifest's problem as a second sentence.
    EXPECT_EQ(s.last_message().rfind("S01-a00-t02: failed: ", 0), 0u) << s.last_message();
    EXPECT_TRUE(contains(s.last_message(), ". session.json not updated: ")) << s.last_message();
  }
  const SessionManifest mem = rec.manifest();
  EXPECT_EQ(mem.trials[1].status, "pending");
  EXPECT_EQ(mem.trials[2].status, "pending");
  EXPECT_EQ(mem.trials[2].clip, "");

  fs.used_ref() = 0;  // the operator freed space
  ASSERT_TRUE(rec.start_trial(30'000 * kMs));
  EXPECT_TRUE(file_exists(tmp.file("session.json.reserve"))) << "the reserve is held again before the take";
  feed(rec, 30'000 * kMs, 30'200 * kMs);
  ASSERT_TRUE(rec.stop_trial(30'200 * kMs));
  EXPECT_FALSE(contains(rec.status().last_message(), "session.json not updated")) << rec.status().last_message();
  auto m = load_manifest(tmp.path());
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_EQ(m->trials[1].status, "complete");
  EXPECT_TRUE(file_exists(tmp.file(m->trials[1].clip))) << m->trials[1].clip;
  EXPECT_NE(m->trials[1].clip, "S01-a00-t02.clip");  // a new take: the failed ones stay as they are
  EXPECT_EQ(m->trials[2].status, "pending");
  EXPECT_EQ(rec.status().trial_id(), "S01-a00-t03");
}

// The disk fills just as the operator stops: the take fails at its footer, the stop says so, and its trial stays
// current (it did move on to the next trial, so that "start the trial to retry it" recorded another one).
TEST(SessionFailedTakes, ATakeThatFailsAsItStopsStaysCurrentAndTheStopSaysSo) {
  TempDir tmp;
  FaultyFileSystem fs(1 << 20);
  SessionRecorder rec(fs, nullptr);
  ASSERT_TRUE(rec.start(plan_of(2), tmp.path(), 0));
  ASSERT_TRUE(rec.start_trial(0));
  feed(rec, 0, 200 * kMs);
  fs.used_ref() = fs.budget_bytes();
  const core::Status st = rec.stop_trial(200 * kMs);
  ASSERT_FALSE(st);
  EXPECT_TRUE(contains(st.error().message, "S01-a00-t01: failed: ")) << st.error().message;
  EXPECT_EQ(rec.status().trial_id(), "S01-a00-t01");
  EXPECT_EQ(rec.status().last_trial_status(), "failed");
  fs.used_ref() = 0;
  ASSERT_TRUE(rec.start_trial(1000 * kMs));
  feed(rec, 1000 * kMs, 1200 * kMs);
  ASSERT_TRUE(rec.stop_trial(1200 * kMs));
  const SessionManifest m = rec.manifest();
  EXPECT_EQ(m.trials[0].status, "complete");
  EXPECT_EQ(m.trials[0].clip, "S01-a00-t01-r2.clip");
  EXPECT_EQ(m.trials[1].status, "pending");
  EXPECT_EQ(rec.status().trial_id(), "S01-a00-t02");
}

// The motion trigger on a disk that stays full: the first reach's take fails, and the reaches after it make no
// take (each would be another failed file) until the operator starts the trial; then the trigger records again.
TEST(SessionFailedTakes, AFailedTakePausesTheMotionTriggerUntilTheOperatorStartsTheTrial) {
  TempDir tmp;
  FaultyFileSystem fs(80 * 1024);  // the manifest and its 64 KiB reserve, then a few KiB of clip
  std::size_t failed_takes = 0;
  SessionRecorder rec(fs, [&](const v1::SessionEvent& e) {
    if (e.kind() == v1::SessionEvent::TRIAL_FAILED && !e.trial_id().empty() &&
        e.message().rfind("session.json", 0) != 0) {
      ++failed_takes;
    }
  });
  SessionPlan plan = plan_of(2);
  plan.auto_trigger = true;
  ASSERT_TRUE(rec.start(plan, tmp.path(), 0));
  SessionFeed motion;
  core::Nanos t = 0;
  const auto run = [&](core::Nanos ms, double speed_mps) {
    motion.speed_mps = speed_mps;
    feed_session(rec, t, t + ms * kMs, motion);
    t += ms * kMs;
  };
  for (int reach = 0; reach < 4; ++reach) {
    run(1000, 0.0);
    run(600, 0.4);
    run(900, 0.0);
  }
  EXPECT_EQ(failed_takes, 1u) << "one failed take, not one a reach";
  EXPECT_FALSE(rec.trial_running());
  EXPECT_TRUE(contains(rec.status().last_message(), "the motion trigger is paused: start the trial to retry it"))
      << rec.status().last_message();
  EXPECT_EQ(rec.status().trial_id(), "S01-a00-t01");

  fs.used_ref() = 0;  // space again; the operator starts the trial, then the trigger carries on
  ASSERT_TRUE(rec.start_trial(t));
  run(200, 0.0);
  ASSERT_TRUE(rec.stop_trial(t));
  fs.used_ref() = 0;  // (the fault file system's budget is small: room for the next take too)
  run(1000, 0.0);
  run(300, 0.4);
  EXPECT_TRUE(rec.trial_running()) << "the trigger records again after the operator's start";
  EXPECT_EQ(failed_takes, 1u);
}

// On a real full disk: a 200 KiB tmpfs, two failing starts, then remounted at 2 MiB; every
// trial ends complete and every clip the manifest names exists (skips when mount(2) is refused; the test above
// is its twin at the seam).
TEST(SessionFailedTakes, OnARealFullDiskEveryTrialIsRecordedOnceSpaceIsBack) {
  TempDir tmp;
  if (::mount("tmpfs", tmp.path().c_str(), "tmpfs", 0, "size=200k") != 0) {
    GTEST_SKIP() << "cannot mount a 200 KiB tmpfs on " << tmp.path() << ": " << std::strerror(errno)
                 << " (StartsWhileTheDiskStaysFull... covers it at the seam)";
  }
  struct Unmount {
    std::string dir;
    ~Unmount() { ::umount2(dir.c_str(), MNT_DETACH); }
  } unmount{tmp.path()};
  SessionRecorder rec(PosixFileSystem::instance(), nullptr);
  ASSERT_TRUE(rec.start(plan_of(3), tmp.path(), 0));
  ASSERT_TRUE(rec.start_trial(0));
  feed(rec, 0, 30'000 * kMs);  // far more than 200 KiB
  ASSERT_FALSE(rec.trial_running());
  for (int k = 0; k < 2; ++k) {  // the disk is still full: the start fails at once or the take soon does
    const core::Nanos t0 = (31'000 + k * 31'000) * kMs;
    if (rec.start_trial(t0)) feed(rec, t0, t0 + 30'000 * kMs);
    EXPECT_FALSE(rec.trial_running());
    EXPECT_EQ(rec.status().trial_id(), "S01-a00-t01") << "a full disk must not use up the following trials";
  }
  ASSERT_EQ(::mount("tmpfs", tmp.path().c_str(), "tmpfs", MS_REMOUNT, "size=2m"), 0) << std::strerror(errno);
  for (int k = 0; k < 3; ++k) {
    const core::Nanos t0 = (100'000 + k * 1000) * kMs;
    ASSERT_TRUE(rec.start_trial(t0)) << rec.status().last_message();
    feed(rec, t0, t0 + 200 * kMs);
    ASSERT_TRUE(rec.stop_trial(t0 + 200 * kMs));
  }
  auto m = load_manifest(tmp.path());
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_EQ(m->state, "finished");
  for (const auto& t : m->trials) {
    EXPECT_EQ(t.status, "complete") << t.trial_id << ": " << t.message;
    EXPECT_TRUE(file_exists(tmp.file(t.clip))) << t.clip;
  }
  EXPECT_TRUE(contains(m->trials[0].message, "earlier: take S01-a00-t01")) << m->trials[0].message;
}

TEST(SessionFailedTakes, AnInterruptedTakeSaysWhyAsTheCallerOfSuspendPutsIt) {
  TempDir tmp;
  SessionRecorder rec(PosixFileSystem::instance(), nullptr);
  ASSERT_TRUE(rec.start(plan_of(2), tmp.path(), 0));
  ASSERT_TRUE(rec.start_trial(0));
  feed(rec, 0, 200 * kMs);
  ASSERT_TRUE(rec.suspend(200 * kMs, "graspd stopped"));
  auto m = load_manifest(tmp.path());
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_EQ(m->trials[0].status, "pending");
  EXPECT_TRUE(contains(m->trials[0].message, "interrupted: graspd stopped")) << m->trials[0].message;
  EXPECT_FALSE(contains(m->trials[0].message, "operator")) << m->trials[0].message;
}

TEST(SessionFailedTakes, ResumeSaysWhatItRecoveredInTheStatus) {
  TempDir tmp;
  {
    SessionRecorder rec(PosixFileSystem::instance(), nullptr);
    ASSERT_TRUE(rec.start(plan_of(2), tmp.path(), 0));
    ASSERT_TRUE(rec.start_trial(0));
    feed(rec, 0, 1000 * kMs);
  }  // as kill -9 leaves it
  SessionRecorder rec(PosixFileSystem::instance(), nullptr);
  ASSERT_TRUE(rec.resume(tmp.path(), 5000 * kMs));
  const std::string msg = rec.status().last_message();
  EXPECT_TRUE(contains(msg, "take S01-a00-t01.clip interrupted, recovered ")) << msg;
  EXPECT_TRUE(contains(msg, "frames (incomplete)")) << msg;
}

// A manifest from before failed takes were retried: a trial "failed", its take kept as .clip.partial. Resume makes
// the partial a final clip (its frames readable), puts the trial back to pending and goes on there, instead of
// calling the session finished.
TEST(SessionFailedTakes, ResumeRetriesATrialAnOlderManifestCallsFailedAndRecoversItsPartial) {
  TempDir tmp;
  {
    SessionRecorder rec(PosixFileSystem::instance(), nullptr);
    ASSERT_TRUE(rec.start(plan_of(2), tmp.path(), 0));
    ASSERT_TRUE(rec.start_trial(0));
    feed(rec, 0, 200 * kMs);
    ASSERT_TRUE(rec.stop_trial(200 * kMs));
    ASSERT_TRUE(rec.start_trial(300 * kMs));
    feed(rec, 300 * kMs, 800 * kMs);
  }  // the second take left as .clip.partial
  ASSERT_TRUE(file_exists(tmp.file("S01-a00-t02.clip.partial")));
  auto old = load_manifest(tmp.path());
  ASSERT_TRUE(old) << old.error().message;
  old->state = "suspended";
  old->trials[1].status = "failed";
  old->trials[1].clip = "S01-a00-t02.clip.partial";
  old->trials[1].message = "disk full";
  ASSERT_TRUE(save_manifest(PosixFileSystem::instance(), tmp.path(), *old));

  SessionRecorder rec(PosixFileSystem::instance(), nullptr);
  ASSERT_TRUE(rec.resume(tmp.path(), 5000 * kMs));
  EXPECT_TRUE(rec.active());
  EXPECT_EQ(rec.status().trial_id(), "S01-a00-t02");
  const std::string msg = rec.status().last_message();
  EXPECT_TRUE(contains(msg, "failed take S01-a00-t02.clip.partial recovered as S01-a00-t02.clip (")) << msg;
  EXPECT_TRUE(file_exists(tmp.file("S01-a00-t02.clip")));
  EXPECT_FALSE(file_exists(tmp.file("S01-a00-t02.clip.partial")));
  const SessionManifest m = rec.manifest();
  EXPECT_EQ(m.trials[1].status, "pending");
  EXPECT_EQ(m.trials[1].clip, "S01-a00-t02.clip");
  EXPECT_TRUE(contains(m.trials[1].message, "take S01-a00-t02.clip failed (disk full")) << m.trials[1].message;
  ASSERT_TRUE(rec.start_trial(6000 * kMs));
  feed(rec, 6000 * kMs, 6200 * kMs);
  ASSERT_TRUE(rec.stop_trial(6200 * kMs));
  EXPECT_EQ(rec.manifest().trials[1].status, "complete");
  EXPECT_NE(rec.manifest().trials[1].clip, "S01-a00-t02.clip") << "a new take";
}

}  // namespace
}  // namespace graspd::recorder
