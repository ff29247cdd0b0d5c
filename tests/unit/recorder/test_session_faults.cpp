// The session recorder's faults: a device lost mid-trial (incomplete, DEVICE_LOST / DEVICE_BACK / GAP in the
// clip, redo), disk full at the write seam (trial failed, earlier clips intact, the operator told), and resume
// after a crash mid-trial (the .partial recovered as an incomplete clip, the trial recorded again).
#include <sys/mount.h>

#include <gtest/gtest.h>

#include <cerrno>
#include <cstring>

#include <algorithm>

#include "recorder/clip_reader.hpp"
#include "recorder/session.hpp"
#include "tests/unit/recorder/clip_fixtures.hpp"
#include "tests/unit/recorder/session_fixtures.hpp"

namespace graspd::recorder {
namespace {

using namespace testing;
constexpr core::Nanos kMs = core::kNsPerMs;

SessionPlan plan_of(std::uint32_t attempts) { return session_plan_of(attempts); }
void feed(SessionRecorder& rec, core::Nanos from_ns, core::Nanos to_ns, bool glove = true) {
  feed_session(rec, from_ns, to_ns, glove);
}

ClipScan scan_file(const std::string& path) {
  auto data = read_whole_file(path);
  EXPECT_TRUE(data) << path;
  return data ? scan_clip(*data) : ClipScan{};
}

const v1::TrialEvent* find_event(const ClipScan& c, v1::TrialEventKind kind) {
  auto it = std::find_if(c.events.begin(), c.events.end(), [&](const auto& e) { return e.kind() == kind; });
  return it == c.events.end() ? nullptr : &*it;
}

TEST(SessionFaults, DeviceLostMidTrialMakesItIncompleteWithTheGapAndRedoRecordsItAgain) {
  TempDir tmp;
  std::vector<v1::SessionEvent> events;
  SessionRecorder rec(PosixFileSystem::instance(), [&](const v1::SessionEvent& e) { events.push_back(e); });
  ASSERT_TRUE(rec.start(plan_of(2), tmp.path(), 0));
  ASSERT_TRUE(rec.start_trial(0));
  feed(rec, 0, 500 * kMs);
  rec.on_device_state(v1::CLIP_DEVICE_CYBERGLOVE, false, "EOF on read", 500 * kMs);
  feed(rec, 500 * kMs, 1300 * kMs, /*glove=*/false);
  v1::DeviceStatus back;
  back.set_device("glove");
  back.set_kind("cyberglove");
  back.set_state(v1::DEVICE_STATE_CONNECTED);
  back.set_message("handshake ok");
  rec.on_device_status(back, 1300 * kMs);
  feed(rec, 1300 * kMs, 1600 * kMs);
  ASSERT_TRUE(rec.stop_trial(1600 * kMs));

  const ClipScan c = scan_file(tmp.file("S01-a00-t01.clip"));
  ASSERT_TRUE(c.complete());
  EXPECT_EQ(c.footer->status(), v1::CLIP_STATUS_INCOMPLETE);
  const auto* lost = find_event(c, v1::TRIAL_EVENT_DEVICE_LOST);
  const auto* is_back = find_event(c, v1::TRIAL_EVENT_DEVICE_BACK);
  const auto* gap = find_event(c, v1::TRIAL_EVENT_GAP);
  ASSERT_TRUE(lost && is_back && gap);
  EXPECT_EQ(lost->device(), v1::CLIP_DEVICE_CYBERGLOVE);
  EXPECT_EQ(lost->host_ns(), 500 * kMs);
  EXPECT_EQ(gap->gap_ns(), 800 * kMs);
  EXPECT_EQ(gap->device(), v1::CLIP_DEVICE_CYBERGLOVE);
  EXPECT_TRUE(find_event(c, v1::TRIAL_EVENT_INCOMPLETE));

  auto m = load_manifest(tmp.path());
  EXPECT_EQ(m->trials[0].status, "incomplete");
  EXPECT_NE(m->trials[0].message.find("cyberglove lost"), std::string::npos) << m->trials[0].message;
  EXPECT_NE(m->trials[0].message.find("800 ms"), std::string::npos) << m->trials[0].message;
  EXPECT_EQ(events.back().kind(), v1::SessionEvent::TRIAL_INCOMPLETE);
  EXPECT_EQ(rec.status().last_trial_status(), "incomplete");

  // The device is back: the next take of the same trial is complete.
  ASSERT_TRUE(rec.redo(1700 * kMs));
  ASSERT_TRUE(rec.start_trial(1800 * kMs));
  feed(rec, 1800 * kMs, 2200 * kMs);
  ASSERT_TRUE(rec.stop_trial(2200 * kMs));
  EXPECT_EQ(scan_file(tmp.file("S01-a00-t01-r2.clip")).footer->status(), v1::CLIP_STATUS_COMPLETE);
  EXPECT_EQ(load_manifest(tmp.path())->trials[0].status, "complete");
}

TEST(SessionFaults, ADeviceLostBeforeTheStartMakesTheTakeIncomplete) {
  TempDir tmp;
  SessionRecorder rec(PosixFileSystem::instance(), nullptr);
  ASSERT_TRUE(rec.start(plan_of(1), tmp.path(), 0));
  rec.on_device_state(v1::CLIP_DEVICE_GYPSY, false, "ENODEV", 10 * kMs);
  ASSERT_TRUE(rec.start_trial(20 * kMs));
  ASSERT_TRUE(rec.stop_trial(300 * kMs));
  const ClipScan c = scan_file(tmp.file("S01-a00-t01.clip"));
  EXPECT_EQ(c.footer->status(), v1::CLIP_STATUS_INCOMPLETE);
  EXPECT_TRUE(find_event(c, v1::TRIAL_EVENT_DEVICE_LOST));
}

TEST(SessionFaults, DiskFullFailsTheTrialTellsTheOperatorAndKeepsEarlierClips) {
  TempDir tmp;
  FaultyFileSystem fs(300 * 1024);
  fs.full_once = true;  // the manifest fits again once the clip's failed write freed its cut
  std::vector<v1::SessionEvent> events;
  SessionRecorder rec(fs, [&](const v1::SessionEvent& e) { events.push_back(e); });
  ASSERT_TRUE(rec.start(plan_of(3), tmp.path(), 0));
  ASSERT_TRUE(rec.start_trial(0));
  feed(rec, 0, 200 * kMs);
  ASSERT_TRUE(rec.stop_trial(200 * kMs));
  ASSERT_TRUE(rec.start_trial(300 * kMs));
  feed(rec, 300 * kMs, 20'000 * kMs);  // far more than the budget
  EXPECT_FALSE(rec.trial_running());
  ASSERT_TRUE(fs.hit_full());

  const auto failed = std::find_if(events.begin(), events.end(),
                                   [](const auto& e) { return e.kind() == v1::SessionEvent::TRIAL_FAILED; });
  ASSERT_NE(failed, events.end());
  EXPECT_EQ(failed->trial_id(), "S01-a00-t02");
  EXPECT_NE(failed->message().find("ENOSPC"), std::string::npos) << failed->message();
  EXPECT_NE(rec.status().last_message().find("ENOSPC"), std::string::npos);
  EXPECT_TRUE(scan_file(tmp.file("S01-a00-t01.clip")).complete());
  auto m = load_manifest(tmp.path());
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_EQ(m->trials[0].status, "complete");
  EXPECT_EQ(m->trials[1].status, "pending");  // a failed take's trial is recorded again (the next start)
  EXPECT_EQ(rec.status().last_trial_status(), "failed");
  EXPECT_EQ(rec.status().trial_id(), "S01-a00-t02");
}

// The twin of the injected-ENOSPC test on a real full disk: a 1 MiB tmpfs (skips when mount(2) is refused).
TEST(SessionFaults, OnARealFullDiskTheTrialFailsAndTheEarlierClipSurvives) {
  TempDir tmp;
  if (::mount("tmpfs", tmp.path().c_str(), "tmpfs", 0, "size=1m") != 0) {
    GTEST_SKIP() << "cannot mount a 1 MiB tmpfs on " << tmp.path() << ": " << std::strerror(errno)
                 << " (DiskFullFailsTheTrialTellsTheOperatorAndKeepsEarlierClips covers it at the seam)";
  }
  struct Unmount {
    std::string dir;
    ~Unmount() { ::umount2(dir.c_str(), MNT_DETACH); }
  } unmount{tmp.path()};
  std::vector<v1::SessionEvent> events;
  SessionRecorder rec(PosixFileSystem::instance(), [&](const v1::SessionEvent& e) { events.push_back(e); });
  ASSERT_TRUE(rec.start(plan_of(3), tmp.path(), 0));
  ASSERT_TRUE(rec.start_trial(0));
  feed(rec, 0, 200 * kMs);
  ASSERT_TRUE(rec.stop_trial(200 * kMs));
  ASSERT_TRUE(rec.start_trial(300 * kMs));
  feed(rec, 300 * kMs, 60'000 * kMs);
  EXPECT_FALSE(rec.trial_running());
  const bool failed = std::any_of(events.begin(), events.end(), [](const auto& e) {
    return e.kind() == v1::SessionEvent::TRIAL_FAILED && e.message().find("ENOSPC") != std::string::npos;
  });
  EXPECT_TRUE(failed);
  EXPECT_TRUE(scan_file(tmp.file("S01-a00-t01.clip")).complete());
  auto m = load_manifest(tmp.path());
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_EQ(m->trials[0].status, "complete");
  EXPECT_EQ(m->trials[1].status, "pending");  // the manifest's reserve was given back so it could say so
  EXPECT_NE(m->trials[1].message.find("ENOSPC"), std::string::npos) << m->trials[1].message;
}

TEST(SessionFaults, ResumeAfterACrashRecoversThePartialAndRecordsThatTrialAgain) {
  TempDir tmp;
  {
    SessionRecorder rec(PosixFileSystem::instance(), nullptr);
    ASSERT_TRUE(rec.start(plan_of(3), tmp.path(), 0));
    ASSERT_TRUE(rec.start_trial(0));
    feed(rec, 0, 300 * kMs);
    ASSERT_TRUE(rec.stop_trial(300 * kMs));
    ASSERT_TRUE(rec.start_trial(400 * kMs));
    feed(rec, 400 * kMs, 1400 * kMs);
    // Destroyed mid-trial without a stop: what a kill -9 leaves (a .partial and a manifest saying recording).
  }
  ASSERT_TRUE(file_exists(tmp.file("S01-a00-t02.clip.partial")));
  EXPECT_EQ(load_manifest(tmp.path())->trials[1].status, "recording");

  std::vector<v1::SessionEvent> events;
  SessionRecorder rec(PosixFileSystem::instance(), [&](const v1::SessionEvent& e) { events.push_back(e); });
  ASSERT_TRUE(rec.resume(tmp.path(), 5000 * kMs));
  EXPECT_FALSE(file_exists(tmp.file("S01-a00-t02.clip.partial")));
  const ClipScan recovered = scan_file(tmp.file("S01-a00-t02.clip"));
  ASSERT_TRUE(recovered.complete());
  EXPECT_EQ(recovered.footer->status(), v1::CLIP_STATUS_INCOMPLETE);
  EXPECT_TRUE(find_event(recovered, v1::TRIAL_EVENT_RECOVERED));
  EXPECT_GE(recovered.last_frame_ns, 1390 * kMs - 100 * kMs);  // at most the last 100 ms lost

  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events[0].kind(), v1::SessionEvent::SESSION_RESUMED);
  auto m = load_manifest(tmp.path());
  EXPECT_EQ(m->state, "active");
  EXPECT_EQ(m->trials[0].status, "complete");  // finished trials are not redone
  EXPECT_EQ(m->trials[1].status, "pending");
  EXPECT_NE(m->trials[1].message.find("recovered"), std::string::npos) << m->trials[1].message;
  EXPECT_EQ(rec.status().trial_id(), "S01-a00-t02");

  ASSERT_TRUE(rec.start_trial(6000 * kMs));
  feed(rec, 6000 * kMs, 6500 * kMs);
  ASSERT_TRUE(rec.stop_trial(6500 * kMs));
  EXPECT_TRUE(scan_file(tmp.file("S01-a00-t02-r2.clip")).complete());
  EXPECT_TRUE(scan_file(tmp.file("S01-a00-t01.clip")).complete());
  EXPECT_EQ(rec.status().trial_id(), "S01-a00-t03");
}

TEST(SessionFaults, StartRefusesADirectoryThatHoldsASession) {
  TempDir tmp;
  SessionRecorder a(PosixFileSystem::instance(), nullptr);
  ASSERT_TRUE(a.start(plan_of(1), tmp.path(), 0));
  SessionRecorder b(PosixFileSystem::instance(), nullptr);
  const auto st = b.start(plan_of(1), tmp.path(), 0);
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("session resume"), std::string::npos);
}

}  // namespace
}  // namespace graspd::recorder
