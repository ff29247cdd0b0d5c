// `graspctl session` end to end over ptys: emulated devices (`graspctl emulate subject`, or the glove and the
// exoskeleton emulators apart) feeding `graspctl session start|resume` driven by piped commands. Two trials
// recorded and verified, each clip carrying the glove's start-up exchange, from which `clip replay --serve`
// answers the real driver; --auto records on motion onset / offset; kill -9 mid-trial, then resume recovers the
// clip (≤ 100 ms lost) and continues; the glove emulator killed and restarted mid-trial makes that trial
// incomplete with a GAP, the glove reconnects and the next trial is complete and carries the new start-up.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "drivers/cyberglove/driver.hpp"
#include "recorder/clip_reader.hpp"
#include "recorder/clip_replay_walk.hpp"
#include "recorder/file_sink.hpp"
#include "recorder/session_manifest.hpp"
#include "tests/e2e/session/session_proc.hpp"
#include "tests/support/serial_opener.hpp"

namespace graspd::e2e {
namespace {

namespace fs = std::filesystem;
constexpr core::Nanos kSec = core::kNsPerSec;
constexpr core::Nanos kMs = core::kNsPerMs;
const std::string kGraspctl = GRASPCTL_PATH;
const std::string kSubject = std::string(GRASPD_SOURCE_DIR) + "/tests/fixtures/subjects/S01.toml";

std::string fresh_dir(const std::string& name) {
  const std::string d = std::string(GRASPD_BINARY_DIR) + "/session-e2e/" + name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// Points link at target, replacing it atomically (as udev moves a symlink to a replugged device).
void relink(const std::string& target, const std::string& link) {
  const std::string tmp = link + ".tmp";
  fs::remove(tmp);
  fs::create_symlink(target, tmp);
  fs::rename(tmp, link);
}

// `graspctl emulate subject --loop`: both devices on one timeline; glove and exo pty paths from its stdout.
struct Subject {
  Proc proc{{kGraspctl, "emulate", "subject", "--subject", kSubject, "--loop", "--jitter-ms", "0.5"}};
  std::string glove, exo;
  Subject() {
    const std::string g = proc.wait_for("glove ", 10 * kSec), e = proc.wait_for("exo ", 10 * kSec);
    if (!g.empty()) glove = g.substr(6);
    if (!e.empty()) exo = e.substr(4);
  }
};

// One emulator on a pty (`graspctl emulate cyberglove|gypsy --pty`); its first stdout line is the path.
struct Emulator {
  std::unique_ptr<Proc> proc;
  std::string path;
  explicit Emulator(const std::string& device) { restart(device); }
  void restart(const std::string& device) {
    proc = std::make_unique<Proc>(std::vector<std::string>{kGraspctl, "emulate", device, "--pty"});
    path = proc->wait_line([](const std::string& l) { return l.rfind("/dev/", 0) == 0; }, 10 * kSec);
  }
};

std::vector<std::string> session_args(const std::string& dir, const std::string& glove, const std::string& exo,
                                      std::vector<std::string> extra) {
  std::vector<std::string> a = {kGraspctl, "session", "start", "--subject", kSubject, "--object", "box",
                                "--center", "0.40,-0.06,1.15", "--size", "0.26,0.26,0.30", "--out", dir,
                                "--glove", glove, "--exo", exo, "--angles", "0"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

// The device's last status line says CONNECTED (status lines are printed on every state change).
bool connected(Proc& p, const std::string& device) {
  const core::Nanos end = core::monotonic_now_ns() + 10 * kSec;
  while (core::monotonic_now_ns() < end) {
    std::string last;
    for (const auto& l : p.lines()) {
      if (l.find("device_status") != std::string::npos && l.find("\"" + device + "\"") != std::string::npos) last = l;
    }
    if (last.find("DEVICE_STATE_CONNECTED") != std::string::npos) return true;
    p.drain_for(50 * kMs);
  }
  return false;
}

// Starts a trial, records for ms, stops it; returns the line of the event that ended it.
std::string record_trial(Proc& p, core::Nanos ns) {
  p.send("start");
  if (p.wait_for("TRIAL_STARTED", 5 * kSec).empty()) return "";
  p.drain_for(ns);
  p.send("stop");
  return p.wait_line([](const std::string& l) {
    return l.find("TRIAL_STOPPED") != std::string::npos || l.find("TRIAL_INCOMPLETE") != std::string::npos ||
           l.find("TRIAL_FAILED") != std::string::npos;
  }, 5 * kSec);
}

int run_rc(const std::string& cmd) { return WEXITSTATUS(std::system((cmd + " >/dev/null 2>&1").c_str())); }

recorder::ClipScan scan(const std::string& path, core::Nanos* last_raw_ns = nullptr) {
  auto data = recorder::read_whole_file(path);
  if (!data) return {};
  recorder::ScanVisitors v;
  if (last_raw_ns) {
    v.on_raw = [&](const v1::RawChunk& r, std::uint64_t) { *last_raw_ns = std::max(*last_raw_ns, r.host_ns()); };
  }
  return recorder::scan_clip(*data, v);
}

bool has_event(const recorder::ClipScan& c, v1::TrialEventKind kind) {
  return std::any_of(c.events.begin(), c.events.end(), [&](const auto& e) { return e.kind() == kind; });
}

// The host→device bytes of the glove's start-up exchange the clip carries (RawChunk.startup), in order.
std::string startup_commands(const std::string& clip) {
  auto data = recorder::read_whole_file(clip);
  if (!data) return "";
  std::string out;
  for (const auto& o : recorder::walk_clip(*data).raw) {
    if (o.raw.startup() && o.raw.device() == v1::CLIP_DEVICE_CYBERGLOVE &&
        o.raw.direction() == v1::RAW_DIRECTION_TO_DEVICE) {
      out += o.raw.data();
    }
  }
  return out;
}

// `graspctl clip replay CLIP --serve`, the real CyberGlove driver on its glove pty: the driver's start-up must be
// answered from the clip's own recorded exchange, then the take's records stream. Returns the records read.
std::size_t serve_to_the_driver(const std::string& clip, std::string& serve_log) {
  Proc serve({kGraspctl, "clip", "replay", clip, "--serve"}, /*merge_stderr=*/true);
  const std::string line = serve.wait_for("glove ", 10 * kSec);
  if (line.empty()) {
    serve_log = serve.output();
    return 0;
  }
  const std::string port = line.substr(6);
  drivers::cyberglove::DriverConfig config;
  config.max_reconnect_attempts = 0;
  drivers::cyberglove::Driver driver(
      graspd::testing::serial_opener(port),
      config);
  std::size_t records = 0;
  if (auto st = driver.start(); st) {
    const core::Nanos end = core::monotonic_now_ns() + 5 * kSec;
    while (core::monotonic_now_ns() < end) {
      auto r = driver.next_sample(20 * kMs);
      if (!r) break;  // the served glove hung up after the recording
      if (r->has_value()) ++records;
    }
  } else {
    serve_log = "driver: " + st.error().message + "\n";
  }
  driver.stop();
  serve.signal(SIGTERM);
  (void)serve.wait_exit(5 * kSec);
  serve_log += serve.output();
  return records;
}

TEST(SessionCli, TwoTrialsRecordedEachClipVerifiesManifestComplete) {
  Subject subject;
  ASSERT_FALSE(subject.glove.empty() || subject.exo.empty()) << subject.proc.output();
  const std::string dir = fresh_dir("two");
  Proc s(session_args(dir, subject.glove, subject.exo, {"--attempts", "2", "--object-margin", "0.05"}));
  ASSERT_TRUE(connected(s, "glove") && connected(s, "exo")) << s.output();
  EXPECT_NE(record_trial(s, 1 * kSec).find("TRIAL_STOPPED"), std::string::npos) << s.output();
  EXPECT_NE(record_trial(s, 1 * kSec).find("TRIAL_STOPPED"), std::string::npos) << s.output();
  EXPECT_FALSE(s.wait_for("SESSION_FINISHED", 2 * kSec).empty()) << s.output();
  s.send("quit");
  EXPECT_EQ(s.wait_exit(5 * kSec), 0) << s.output();
  for (const char* clip : {"S01-a00-t01.clip", "S01-a00-t02.clip"}) {
    EXPECT_EQ(run_rc(kGraspctl + " clip verify " + dir + "/" + clip), 0) << clip;
    const auto c = scan(dir + "/" + clip);
    ASSERT_TRUE(c.footer) << clip;
    EXPECT_EQ(c.footer->status(), v1::CLIP_STATUS_COMPLETE);
    EXPECT_GT(c.footer->frame_count(), 50u) << clip;   // ~1 s of glove frames
    EXPECT_GT(c.footer->raw_count_by_device_size(), 2);
    ASSERT_TRUE(c.header) << clip;
    EXPECT_EQ(c.header->object_margin_m(), 0.05) << clip << ": --object-margin in every clip header";
  }
  // Both takes of this uninterrupted session carry the glove's start-up (Ctrl-C first, S last), and the first
  // one, served, answers the real driver from it.
  for (const char* clip : {"S01-a00-t01.clip", "S01-a00-t02.clip"}) {
    const std::string commands = startup_commands(dir + "/" + clip);
    ASSERT_GE(commands.size(), 4u) << clip;
    EXPECT_EQ(commands.front(), '\x03') << clip;
    EXPECT_NE(commands.find("?G"), std::string::npos) << clip;
    EXPECT_EQ(commands.back(), 'S') << clip;
  }
  // Replayed offline, every glove byte decodes (the exchange says the record format; the header names the port
  // only), every frame inside the clip pairs with the re-fused frame of its glove sample, and the joint angles and
  // cf, pure functions of the bytes, re-fuse exactly. (Frame times are not checked here: a loaded host's arrival
  // jitter can pass the replay's 4 ms tolerance; it does not move the pairing, which goes by order.)
  Proc replay({kGraspctl, "clip", "replay", dir + "/S01-a00-t01.clip"});
  replay.wait_exit(10 * kSec);
  const std::string replayed = replay.output();
  const auto glove_at = replayed.find("cyberglove (");
  const std::string glove =  // the glove's report lines
      glove_at == std::string::npos ? "" : replayed.substr(glove_at, replayed.find("gypsy (") - glove_at);
  EXPECT_NE(glove.find("timestamp, status; from the start-up exchange"), std::string::npos) << replayed;
  EXPECT_NE(glove.find(" 0 bad records, 0 discarded bytes"), std::string::npos) << replayed;
  EXPECT_EQ(glove.find("\n  0 records"), std::string::npos) << replayed;
  EXPECT_NE(replayed.find("(0 away from the clip's ends)"), std::string::npos) << replayed;
  EXPECT_NE(replayed.find("hand_rad 0 (frame"), std::string::npos) << replayed;
  EXPECT_NE(replayed.find("cf 0 (frame"), std::string::npos) << replayed;
  std::string log;
  const std::size_t records = serve_to_the_driver(dir + "/S01-a00-t01.clip", log);
  EXPECT_GT(records, 50u) << log;  // ~1 s of glove records
  EXPECT_NE(log.find("start-up recorded (the take's start-up copy)"), std::string::npos) << log;
  EXPECT_EQ(log.find("matched no recorded command"), std::string::npos) << log;
  EXPECT_EQ(log.find("never sent the recorded command"), std::string::npos) << log;
  auto m = recorder::load_manifest(dir);
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_EQ(m->state, "finished");
  EXPECT_EQ(m->object_margin_m, 0.05);
  for (const auto& t : m->trials) EXPECT_EQ(t.status, "complete") << t.trial_id;
  Proc status({kGraspctl, "session", "status", dir, "--json"});
  EXPECT_FALSE(status.wait_for("\"complete\":2", 5 * kSec).empty()) << status.output();
}

// stop already moves on, so a `next` after it skips the trial stop moved to: the session says which trial it
// skipped and where it is now, that trial stays pending, and the help says what n does.
TEST(SessionCli, NextAfterStopSaysItSkippedTheTrialStopMovedToAndHelpSaysSo) {
  Subject subject;
  ASSERT_FALSE(subject.glove.empty() || subject.exo.empty()) << subject.proc.output();
  const std::string dir = fresh_dir("next-after-stop");
  Proc s(session_args(dir, subject.glove, subject.exo, {"--attempts", "3"}), true);
  ASSERT_TRUE(connected(s, "glove") && connected(s, "exo")) << s.output();
  EXPECT_NE(record_trial(s, 300 * kMs).find("TRIAL_STOPPED"), std::string::npos) << s.output();
  s.send("next");
  EXPECT_FALSE(s.wait_for("next skipped S01-a00-t02 (still pending", 5 * kSec).empty()) << s.output();
  EXPECT_NE(s.output().find("now on S01-a00-t03"), std::string::npos) << s.output();
  s.send("quit");
  EXPECT_EQ(s.wait_exit(5 * kSec), 0) << s.output();
  auto m = recorder::load_manifest(dir);
  ASSERT_TRUE(m) << m.error().message;
  const auto skipped = std::find_if(m->trials.begin(), m->trials.end(),
                                    [](const auto& t) { return t.trial_id == "S01-a00-t02"; });
  ASSERT_NE(skipped, m->trials.end());
  EXPECT_EQ(skipped->status, "pending") << "a skipped trial is not lost";
  Proc help({kGraspctl, "session", "start", "--help"});
  EXPECT_FALSE(help.wait_for("n skip the current trial", 5 * kSec).empty()) << help.output();
}

TEST(SessionCli, AutoTriggerRecordsATrialFromMotionOnsetToOffset) {
  Subject subject;
  ASSERT_FALSE(subject.glove.empty() || subject.exo.empty()) << subject.proc.output();
  const std::string dir = fresh_dir("auto");
  Proc s(session_args(dir, subject.glove, subject.exo, {"--attempts", "1", "--auto"}));
  ASSERT_TRUE(connected(s, "glove") && connected(s, "exo")) << s.output();
  const std::string started = s.wait_for("TRIAL_STARTED", 15 * kSec);
  ASSERT_FALSE(started.empty()) << s.output();
  EXPECT_NE(started.find("motion onset"), std::string::npos) << started;
  EXPECT_FALSE(s.wait_for("TRIAL_STOPPED", 15 * kSec).empty()) << s.output();
  s.send("quit");
  EXPECT_EQ(s.wait_exit(5 * kSec), 0) << s.output();
  EXPECT_EQ(run_rc(kGraspctl + " clip verify " + dir + "/S01-a00-t01.clip"), 0);
  const auto c = scan(dir + "/S01-a00-t01.clip");
  ASSERT_TRUE(c.footer);
  EXPECT_EQ(c.footer->status(), v1::CLIP_STATUS_COMPLETE);
  // The pre-roll: frames from before the START event (the onset).
  ASSERT_FALSE(c.events.empty());
  EXPECT_EQ(c.events.front().kind(), v1::TRIAL_EVENT_START);
  EXPECT_LT(c.first_frame_ns, c.events.front().host_ns() - 300 * kMs);
}

TEST(SessionCli, KillMidTrialThenResumeRecoversTheClipAndContinues) {
  Subject subject;
  ASSERT_FALSE(subject.glove.empty() || subject.exo.empty()) << subject.proc.output();
  const std::string dir = fresh_dir("kill");
  core::Nanos killed_ns = 0;
  {
    Proc s(session_args(dir, subject.glove, subject.exo, {"--attempts", "2"}));
    ASSERT_TRUE(connected(s, "glove") && connected(s, "exo")) << s.output();
    s.send("start");
    ASSERT_FALSE(s.wait_for("TRIAL_STARTED", 5 * kSec).empty()) << s.output();
    s.drain_for(1500 * kMs);
    s.signal(SIGKILL);
    killed_ns = core::monotonic_now_ns();
    EXPECT_EQ(s.wait_exit(5 * kSec), 128 + SIGKILL);
  }
  ASSERT_TRUE(fs::exists(dir + "/S01-a00-t01.clip.partial"));
  EXPECT_EQ(recorder::load_manifest(dir)->trials[0].status, "recording");

  Proc r({kGraspctl, "session", "resume", dir, "--glove", subject.glove, "--exo", subject.exo});
  const std::string resumed = r.wait_for("SESSION_RESUMED", 10 * kSec);
  ASSERT_FALSE(resumed.empty()) << r.output();
  EXPECT_NE(resumed.find("recovered"), std::string::npos) << resumed;
  ASSERT_TRUE(connected(r, "glove") && connected(r, "exo")) << r.output();
  EXPECT_NE(record_trial(r, 500 * kMs).find("TRIAL_STOPPED"), std::string::npos) << r.output();
  r.send("quit");
  EXPECT_EQ(r.wait_exit(5 * kSec), 0) << r.output();

  core::Nanos last_raw_ns = 0;
  const auto recovered = scan(dir + "/S01-a00-t01.clip", &last_raw_ns);
  ASSERT_TRUE(recovered.footer);
  EXPECT_EQ(recovered.footer->status(), v1::CLIP_STATUS_INCOMPLETE);
  EXPECT_TRUE(has_event(recovered, v1::TRIAL_EVENT_RECOVERED));
  const core::Nanos lost_ns = killed_ns - last_raw_ns;
  EXPECT_LE(lost_ns, 100 * kMs) << "the recovered clip ends " << lost_ns / kMs << " ms before the kill";
  std::printf("kill -9 mid-trial: the recovered clip ends %.1f ms before the kill\n", static_cast<double>(lost_ns) / 1e6);
  EXPECT_EQ(run_rc(kGraspctl + " clip verify " + dir + "/S01-a00-t01-r2.clip"), 0);
  auto m = recorder::load_manifest(dir);
  EXPECT_EQ(m->trials[0].status, "complete");
  EXPECT_EQ(m->trials[0].clip, "S01-a00-t01-r2.clip");
  EXPECT_EQ(m->trials[1].status, "pending");
}

TEST(SessionCli, GloveLostMidTrialMakesItIncompleteWithAGapThenTheNextTrialIsComplete) {
  const std::string dir = fresh_dir("glove-lost");
  Emulator glove("cyberglove"), exo("gypsy");
  ASSERT_FALSE(glove.path.empty() || exo.path.empty());
  relink(glove.path, dir + "/glove");
  relink(exo.path, dir + "/exo");
  Proc s(session_args(dir + "/clips", dir + "/glove", dir + "/exo", {"--attempts", "2"}));
  ASSERT_TRUE(connected(s, "glove") && connected(s, "exo")) << s.output();
  s.send("start");
  ASSERT_FALSE(s.wait_for("TRIAL_STARTED", 5 * kSec).empty()) << s.output();
  s.drain_for(500 * kMs);
  glove.proc->signal(SIGKILL);
  ASSERT_FALSE(s.wait_line([](const std::string& l) {
    return l.find("\"glove\"") != std::string::npos && l.find("DEVICE_STATE_LOST") != std::string::npos;
  }, 5 * kSec).empty()) << s.output();
  glove.restart("cyberglove");
  ASSERT_FALSE(glove.path.empty());
  relink(glove.path, dir + "/glove");
  ASSERT_TRUE(connected(s, "glove")) << s.output();
  s.drain_for(300 * kMs);
  s.send("stop");
  EXPECT_FALSE(s.wait_for("TRIAL_INCOMPLETE", 5 * kSec).empty()) << s.output();
  EXPECT_NE(record_trial(s, 500 * kMs).find("TRIAL_STOPPED"), std::string::npos) << s.output();
  s.send("quit");
  EXPECT_EQ(s.wait_exit(5 * kSec), 0) << s.output();

  const auto first = scan(dir + "/clips/S01-a00-t01.clip");
  ASSERT_TRUE(first.footer);
  EXPECT_EQ(first.footer->status(), v1::CLIP_STATUS_INCOMPLETE);
  EXPECT_TRUE(has_event(first, v1::TRIAL_EVENT_DEVICE_LOST));
  EXPECT_TRUE(has_event(first, v1::TRIAL_EVENT_DEVICE_BACK));
  const auto gap = std::find_if(first.events.begin(), first.events.end(),
                                [](const auto& e) { return e.kind() == v1::TRIAL_EVENT_GAP; });
  ASSERT_NE(gap, first.events.end());
  EXPECT_GT(gap->gap_ns(), 0);
  EXPECT_EQ(gap->device(), v1::CLIP_DEVICE_CYBERGLOVE);
  const auto second = scan(dir + "/clips/S01-a00-t02.clip");
  ASSERT_TRUE(second.footer);
  EXPECT_EQ(second.footer->status(), v1::CLIP_STATUS_COMPLETE);
  // The first take carries the start-up from before it; the second the reconnect's, which came after the loss.
  const auto& before = first.startup[v1::CLIP_DEVICE_CYBERGLOVE];
  const auto& after = second.startup[v1::CLIP_DEVICE_CYBERGLOVE];
  ASSERT_GT(before.chunks_to, 0u);
  ASSERT_GT(after.chunks_to, 0u);
  EXPECT_LT(before.last_ns, first.header->start_host_ns());
  EXPECT_GT(after.first_ns, gap->host_ns() - gap->gap_ns());
  auto m = recorder::load_manifest(dir + "/clips");
  EXPECT_EQ(m->trials[0].status, "incomplete");
  EXPECT_NE(m->trials[0].message.find("cyberglove lost"), std::string::npos) << m->trials[0].message;
  EXPECT_EQ(m->trials[1].status, "complete");
}

}  // namespace
}  // namespace graspd::e2e
