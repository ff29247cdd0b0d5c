// The recording session through graspd: graspd (a child, on its graspd.toml) reads `graspctl emulate subject`'s
// ptys (the glove through a cable this test can unplug), and a client drives SessionStart / StartTrial /
// StopTrial over the Unix socket. The clips verify and hold both devices' raw bytes and the fused frames; a glove
// unplugged mid-trial makes that trial incomplete with its gap, the daemon reconnects and the next trial is
// complete; session events reach a subscriber. Each step waits, with a generous deadline, on what it needs (the
// device state in GetStatus, the frames, chunks and events in the running take's file), never on a bare sleep;
// the rig's device side runs at real-time priority (session_harness.hpp says why).
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <thread>

#include "daemon/client.hpp"
#include "recorder/clip_reader.hpp"
#include "recorder/clip_replay.hpp"
#include "session_harness.hpp"

namespace graspd::e2e {
namespace {

namespace fs = std::filesystem;
namespace v1 = graspd::v1;

const std::string kSubject = std::string(GRASPD_SOURCE_DIR) + "/tests/fixtures/subjects/S01.toml";
std::string binary(const std::string& rel) { return std::string(GRASPD_BINARY_DIR) + "/" + rel; }

struct Rig {
  fs::path dir;
  std::unique_ptr<Child> emulator;
  std::unique_ptr<GloveCable> cable;
  std::unique_ptr<Child> graspd;
  std::string address;

  explicit Rig(const std::string& name) {
    dir = fs::temp_directory_path() / ("graspd-session-" + name + "-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    emulator = std::make_unique<Child>(
        std::vector<std::string>{binary("tools/graspctl/graspctl"), "emulate", "subject", "--subject", kSubject,
                                 "--loop", "--seed", "5", "--attempts", "2",
                                 "--realtime-priority", std::to_string(kRigPriority)},
        dir / "emulator.log");
    const std::string glove = wait_for_line(dir / "emulator.log", "glove ", 10);
    const std::string exo = wait_for_line(dir / "emulator.log", "exo ", 10);
    if (glove.empty() || exo.empty()) throw std::runtime_error("emulator printed no ptys: " + read_file(dir / "emulator.log"));
    cable = std::make_unique<GloveCable>(glove, dir / "glove");
    std::ofstream(dir / "graspd.toml") << "[listen.unix]\npath = \"" << (dir / "graspd.sock").string()
                                        << "\"\ngroup = \"\"\n[listen.tcp]\nenabled = false\n[files]\nsubject = \""
                                        << kSubject << "\"\n[recorder]\nclips_dir = \"" << (dir / "clips").string()
                                        << "\"\n[[device]]\nname = \"glove\"\nkind = \"cyberglove\"\npath = \""
                                        << (dir / "glove").string() << "\"\n[[device]]\nname = \"exo\"\nkind = "
                                        << "\"gypsy\"\npath = \"" << exo << "\"\n";
    address = "unix:" + (dir / "graspd.sock").string();
    start_graspd();
  }
  // Returns once graspd accepts a connection (or after 10 s): the socket file appears at bind(), and a connect
  // before listen() is refused, which a loaded host makes long enough to hit.
  void start_graspd() {
    graspd = std::make_unique<Child>(
        std::vector<std::string>{binary("daemon/graspd"), "--config", (dir / "graspd.toml").string()}, dir / "graspd.log");
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (std::chrono::steady_clock::now() < end) {
      if (fs::exists(dir / "graspd.sock") && daemon::Client::connect(address, core::kNsPerSec)) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(25));
    }
  }
  int stop_graspd() {
    const int status = graspd->stop();
    graspd.reset();
    fs::remove(dir / "graspd.sock");
    return status;
  }
};

v1::Reply ask(daemon::Client& c, v1::ClientMessage m) {
  auto r = c.request(std::move(m));
  if (!r) throw std::runtime_error(r.error().message);
  return r->reply();
}

v1::ClientMessage start_trial() { v1::ClientMessage m; m.mutable_start_trial(); return m; }
v1::ClientMessage stop_trial() { v1::ClientMessage m; m.mutable_stop_trial(); return m; }

v1::ClientMessage session_start(const std::string& id) {
  v1::ClientMessage m;
  auto* s = m.mutable_session_start();
  s->set_session_id(id);
  s->set_object("box");
  s->add_angles_deg(0);
  s->add_angles_deg(30);
  s->set_attempts(2);
  s->mutable_object_center()->set_x(0.40);
  s->mutable_object_center()->set_y(-0.06);
  s->mutable_object_center()->set_z(-0.25);
  s->mutable_object_size()->set_x(0.06);
  s->mutable_object_size()->set_y(0.06);
  s->mutable_object_size()->set_z(0.12);
  return m;
}

// Polls GetStatus until the device is in `state` (true) or 10 s pass (false).
bool wait_device(daemon::Client& c, const std::string& device, v1::DeviceState state) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (std::chrono::steady_clock::now() < end) {
    v1::ClientMessage m;
    m.mutable_get_status();
    const v1::Reply r = ask(c, m);
    for (const auto& d : r.status().devices()) {
      if (d.device() == device && d.state() == state) return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

std::string read_command(const std::string& command) {
  std::string out;
  if (FILE* p = ::popen(command.c_str(), "r")) {
    char buf[4096];
    while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) out.append(buf, n);
    ::pclose(p);
  }
  return out;
}

void settle(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

// A take long enough for the clip checks below (> 40 frames, > 20 chunks from each device), with a margin.
bool long_enough(const TakeSoFar& t) { return t.frames >= 60 && t.glove_raw >= 30 && t.exo_raw >= 30; }
std::string describe(const TakeSoFar& t) {
  return (t.found ? "" : "no .clip.partial; ") + std::to_string(t.frames) + " frames, " + std::to_string(t.glove_raw) +
         " glove and " + std::to_string(t.exo_raw) + " exo chunks, lost/back/gap events " + std::to_string(t.lost) +
         "/" + std::to_string(t.back) + "/" + std::to_string(t.gaps);
}

// The glove's joint angles and cf are pure functions of its bytes, so the stored frames, in order, are a run of
// the re-fused ones with exactly the same values. Paired by order, not by time: a replay starts the device clock
// fits cold and its first frame times move by up to the arrival jitter, which on a loaded host passes half a
// frame period and shifts `graspctl clip replay`'s time pairing onto the neighbouring record.
bool same_hand(const v1::ClipFrame& stored, const fusion::FusedFrame& refused) {
  if (stored.hand_rad_size() == 0 || stored.cf() != refused.cf) return false;
  for (int k = 0; k < stored.hand_rad_size(); ++k) {
    if (stored.hand_rad(k) != refused.hand_rad[static_cast<std::size_t>(k)]) return false;
  }
  return true;
}
std::size_t longest_equal_run(const std::vector<v1::ClipFrame>& stored, const std::vector<fusion::FusedFrame>& refused) {
  std::size_t best = 0;
  for (std::size_t i = 0; i < stored.size() && stored.size() - i > best; ++i) {
    for (std::size_t j = 0; j < refused.size(); ++j) {
      std::size_t n = 0;
      while (i + n < stored.size() && j + n < refused.size() && same_hand(stored[i + n], refused[j + n])) ++n;
      best = std::max(best, n);
    }
  }
  return best;
}

struct ClipContents {
  recorder::ClipScan scan;
  std::map<std::pair<std::string, v1::RawDirection>, std::size_t> raw;  // (device name, direction) → chunks
  std::map<std::pair<std::string, v1::RawDirection>, std::size_t> startup;  // the start-up copies alike
  std::size_t frames = 0;
};

ClipContents read_clip(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ClipContents c;
  recorder::ScanVisitors v;
  v.on_raw = [&](const v1::RawChunk& r, std::uint64_t) {
    ++(r.startup() ? c.startup : c.raw)[{r.device_name(), r.direction()}];
  };
  v.on_frame = [&](const v1::ClipFrame&, std::uint64_t) { ++c.frames; };
  c.scan = recorder::scan_clip(bytes, v);
  return c;
}

std::vector<fs::path> clips_in(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.path().extension() == ".clip") out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<v1::SessionEvent> drain_events(daemon::Client& sub, std::size_t want) {
  std::vector<v1::SessionEvent> out;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (out.size() < want && std::chrono::steady_clock::now() < end) {
    auto m = sub.read(100 * core::kNsPerMs);
    if (m && m->has_session_event()) out.push_back(m->session_event());
  }
  return out;
}

TEST(DaemonSession, RequestsWithoutASessionAreRefusedWithFailedPrecondition) {
  Rig rig("nosession");
  auto c = daemon::Client::connect(rig.address);
  ASSERT_TRUE(c) << c.error().message << "\n" << read_file(rig.dir / "graspd.log");
  const v1::Reply r = ask(*c, start_trial());
  ASSERT_TRUE(r.has_error());
  EXPECT_EQ(r.error().code(), v1::ERROR_FAILED_PRECONDITION);
  EXPECT_NE(r.error().message().find("no session"), std::string::npos) << r.error().message();
  v1::ClientMessage bad = session_start("x/y");
  const v1::Reply refused = ask(*c, bad);
  ASSERT_TRUE(refused.has_error());
  EXPECT_EQ(refused.error().code(), v1::ERROR_INVALID_ARGUMENT);
  EXPECT_NE(refused.error().message().find("session_start.session_id"), std::string::npos);
  v1::ClientMessage status;
  status.mutable_session_status();
  const v1::Reply s = ask(*c, status);
  EXPECT_TRUE(s.ok());
  EXPECT_FALSE(s.session().active());
}

TEST(DaemonSession, ASessionLeftByAStoppedDaemonIsResumedByTheNextOne) {
  Rig rig("resume");
  {
    auto c = daemon::Client::connect(rig.address);
    ASSERT_TRUE(c) << c.error().message << "\n" << read_file(rig.dir / "graspd.log");
    const v1::Reply started = ask(*c, session_start("")); // "" = <subject>-<object>-<UTC time>
    ASSERT_TRUE(started.ok()) << started.error().message();
    EXPECT_EQ(started.session().session_id().rfind("S01-box-", 0), 0u) << started.session().session_id();
    const v1::Reply again = ask(*c, session_start("other"));
    ASSERT_TRUE(again.has_error());
    EXPECT_EQ(again.error().code(), v1::ERROR_FAILED_PRECONDITION);
  }
  const std::string id = [&] {
    auto c = daemon::Client::connect(rig.address);
    v1::ClientMessage m;
    m.mutable_get_status();
    return ask(*c, m).status().session().session_id();
  }();
  EXPECT_EQ(rig.stop_graspd(), 0) << read_file(rig.dir / "graspd.log");  // SIGTERM: the session is suspended
  rig.start_graspd();
  auto c = daemon::Client::connect(rig.address);
  ASSERT_TRUE(c) << c.error().message;
  v1::ClientMessage resume;
  resume.mutable_session_resume();  // "" = the newest interrupted session under recorder.clips_dir
  const v1::Reply resumed = ask(*c, resume);
  ASSERT_TRUE(resumed.ok()) << resumed.error().message();
  EXPECT_TRUE(resumed.session().active());
  EXPECT_EQ(resumed.session().session_id(), id);
  v1::ClientMessage get;
  get.mutable_get_status();
  EXPECT_EQ(ask(*c, get).status().object_name(), "box");  // the plan's object is the matcher's again
}

TEST(DaemonSession, TrialsRecordBothDevicesAndAGloveUnpluggedMidTrialMakesItIncompleteWithAGap) {
  Rig rig("trials");
  auto c = daemon::Client::connect(rig.address);
  ASSERT_TRUE(c) << c.error().message << "\n" << read_file(rig.dir / "graspd.log");
  auto sub = daemon::Client::connect(rig.address);
  ASSERT_TRUE(sub);
  v1::ClientMessage subscribe;
  subscribe.mutable_subscribe()->add_streams(v1::STREAM_SESSION_EVENTS);
  ASSERT_TRUE(sub->request(subscribe));
  ASSERT_TRUE(wait_device(*c, "glove", v1::DEVICE_STATE_CONNECTED)) << read_file(rig.dir / "graspd.log");
  ASSERT_TRUE(wait_device(*c, "exo", v1::DEVICE_STATE_CONNECTED)) << read_file(rig.dir / "graspd.log");

  const v1::Reply started = ask(*c, session_start("e2e"));
  ASSERT_TRUE(started.ok()) << started.error().message();
  EXPECT_TRUE(started.session().active());
  EXPECT_EQ(started.session().clips_total(), 4u);
  const fs::path session_dir = rig.dir / "clips" / "e2e";
  EXPECT_EQ(started.session().session_dir(), session_dir.string());

  // Trial 1: complete. (When it is not, the cable's longest quiet says whether the rig itself went silent.)
  ASSERT_TRUE(ask(*c, start_trial()).ok());
  (void)rig.cable->take_longest_quiet_ns();
  const TakeSoFar one = wait_for_take(session_dir, long_enough, 20);
  ASSERT_TRUE(long_enough(one)) << describe(one) << "\n" << read_file(rig.dir / "graspd.log");
  const v1::Reply first = ask(*c, stop_trial());
  ASSERT_TRUE(first.ok()) << first.error().message();
  EXPECT_EQ(first.session().last_trial_status(), "complete")
      << first.session().last_message() << "; the cable's longest quiet "
      << rig.cable->take_longest_quiet_ns() / core::kNsPerMs << " ms\n" << read_file(rig.dir / "graspd.log");
  EXPECT_EQ(first.session().clips_done(), 1u);

  // Trial 2: the glove is unplugged mid-trial and plugged back.
  ASSERT_TRUE(ask(*c, start_trial()).ok());
  const TakeSoFar before = wait_for_take(session_dir, [](const TakeSoFar& t) {
    return t.frames >= 30 && t.glove_raw >= 25 && t.exo_raw >= 25; }, 20);
  ASSERT_GE(before.glove_raw, 25u) << describe(before);
  rig.cable->unplug();
  EXPECT_TRUE(wait_device(*c, "glove", v1::DEVICE_STATE_LOST) || wait_device(*c, "glove", v1::DEVICE_STATE_RECONNECTING));
  const TakeSoFar lost = wait_for_take(session_dir, [](const TakeSoFar& t) { return t.lost >= 1; }, 10);
  EXPECT_GE(lost.lost, 1u) << "the take has no DEVICE_LOST: " << describe(lost);
  settle(0.3);  // unplugged for a while: the gap (nothing waits on this)
  rig.cable->plug();
  ASSERT_TRUE(wait_device(*c, "glove", v1::DEVICE_STATE_CONNECTED)) << read_file(rig.dir / "graspd.log");
  // GetStatus shows CONNECTED before the recorder hears of it (DeviceManager::report sets the status, then calls
  // the feeds, which may wait for the recorder's lock): wait for the take's own DEVICE_BACK and GAP, and for the
  // glove streaming into it again.
  const auto streaming_again = [&](const TakeSoFar& t) {
    return t.back >= 1 && t.gaps >= 1 && t.frames >= lost.frames + 20 && t.glove_raw >= lost.glove_raw + 20;
  };
  const TakeSoFar back = wait_for_take(session_dir, streaming_again, 10);
  EXPECT_TRUE(streaming_again(back)) << "at the loss: " << describe(lost) << "; now: " << describe(back);
  const v1::Reply second = ask(*c, stop_trial());
  ASSERT_TRUE(second.ok()) << second.error().message();
  EXPECT_EQ(second.session().last_trial_status(), "incomplete");

  // Trial 3: complete again after the reconnect.
  ASSERT_TRUE(ask(*c, start_trial()).ok());
  (void)rig.cable->take_longest_quiet_ns();
  const TakeSoFar three = wait_for_take(session_dir, long_enough, 20);
  ASSERT_TRUE(long_enough(three)) << describe(three) << "\n" << read_file(rig.dir / "graspd.log");
  const v1::Reply third = ask(*c, stop_trial());
  ASSERT_TRUE(third.ok()) << third.error().message();
  EXPECT_EQ(third.session().last_trial_status(), "complete")
      << third.session().last_message() << "; the cable's longest quiet "
      << rig.cable->take_longest_quiet_ns() / core::kNsPerMs << " ms\n" << read_file(rig.dir / "graspd.log");

  v1::ClientMessage get;
  get.mutable_get_status();
  const v1::Reply status = ask(*c, get);
  EXPECT_EQ(status.status().session().session_id(), "e2e");
  EXPECT_EQ(status.status().session().clips_done(), 2u);  // complete trials (the incomplete one is kept, not done)
  EXPECT_EQ(status.status().object_name(), "box");  // SessionStart's object is the matcher's
  // The pipeline's sinks: the socket server inline, the recorder queued; nothing dropped on this quiet host.
  ASSERT_EQ(status.status().sinks_size(), 2) << status.status().DebugString();
  EXPECT_EQ(status.status().sinks(0).name(), "clients");
  EXPECT_FALSE(status.status().sinks(0).queued());
  EXPECT_EQ(status.status().sinks(1).name(), "recorder");
  EXPECT_TRUE(status.status().sinks(1).queued());
  EXPECT_GT(status.status().sinks(1).delivered(), 100u);
  EXPECT_EQ(status.status().sinks(1).dropped(), 0u);

  // graspctl status shows the session and each device's latency.
  const std::string shown = read_command(binary("tools/graspctl/graspctl") + " status --socket " +
                                         (rig.dir / "graspd.sock").string());
  EXPECT_NE(shown.find("session e2e (active)"), std::string::npos) << shown;
  EXPECT_NE(shown.find("2 of 4 complete"), std::string::npos) << shown;
  EXPECT_NE(shown.find("latency "), std::string::npos) << shown;

  const auto clips = clips_in(session_dir);
  ASSERT_EQ(clips.size(), 3u) << session_dir;
  std::vector<ClipContents> contents;
  for (const auto& p : clips) contents.push_back(read_clip(p));
  std::size_t complete = 0, incomplete = 0;
  for (std::size_t i = 0; i < contents.size(); ++i) {
    ClipContents& k = contents[i];
    ASSERT_TRUE(k.scan.complete()) << clips[i] << ": the clip does not verify";
    // Recorded frames waited for the arm by the one fusion policy, and the header says how long (replay uses it).
    EXPECT_EQ(k.scan.header->fuse_delay_ns(), 40 * core::kNsPerMs) << clips[i];
    EXPECT_GT(k.frames, 40u) << clips[i];
    EXPECT_GT((k.raw[{"glove", v1::RAW_DIRECTION_FROM_DEVICE}]), 20u) << clips[i];
    EXPECT_GT((k.raw[{"exo", v1::RAW_DIRECTION_FROM_DEVICE}]), 20u) << clips[i];
    // Every take carries the glove's latest start-up exchange (graspd opened the glove before the session began),
    // the uninterrupted ones too; the exoskeleton is never written to, so it has none.
    EXPECT_GT((k.startup[{"glove", v1::RAW_DIRECTION_TO_DEVICE}]), 3u) << clips[i];
    EXPECT_GT((k.startup[{"glove", v1::RAW_DIRECTION_FROM_DEVICE}]), 0u) << clips[i];
    EXPECT_EQ((k.startup[{"exo", v1::RAW_DIRECTION_TO_DEVICE}]), 0u) << clips[i];
    EXPECT_LT(k.scan.startup[v1::CLIP_DEVICE_CYBERGLOVE].last_ns, k.scan.header->start_host_ns()) << clips[i];
    EXPECT_GT(k.scan.footer->first_ns(), k.scan.startup[v1::CLIP_DEVICE_CYBERGLOVE].last_ns) << clips[i];  // not in the span
    if (k.scan.footer->status() == v1::CLIP_STATUS_COMPLETE) {
      ++complete;
      // A fixture as it is: the glove's record format comes from that start-up exchange (the header names the
      // port only), every byte decodes and the angles and cf re-fuse exactly (in order: see longest_equal_run).
      const std::string replay = read_command(binary("tools/graspctl/graspctl") + " clip replay " + clips[i].string());
      const auto glove_at = replay.find("cyberglove (");
      const std::string glove = glove_at == std::string::npos ? "" : replay.substr(glove_at, replay.find("gypsy (") - glove_at);
      EXPECT_NE(glove.find("; from the start-up exchange"), std::string::npos) << replay;
      EXPECT_NE(glove.find(" 0 bad records, 0 discarded bytes"), std::string::npos) << replay;
      EXPECT_EQ(glove.find("\n  0 records"), std::string::npos) << replay;
      const std::string bytes = read_file(clips[i]);
      auto refused = recorder::replay_clip(std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()));
      ASSERT_TRUE(refused) << clips[i] << ": " << refused.error().message;
      const std::size_t stored = refused->contents.frames.size(), edges = 2 * recorder::ReplayTolerance{}.edge_frames;
      EXPECT_GE(longest_equal_run(refused->contents.frames, refused->frames) + edges, stored)
          << clips[i] << ": " << stored << " stored, " << refused->frames.size() << " re-fused frames\n" << replay;
    }
    if (k.scan.footer->status() != v1::CLIP_STATUS_INCOMPLETE) continue;
    ++incomplete;
    // The reconnect's start-up exchange was recorded in the take itself: the host's commands to the glove.
    EXPECT_GT((k.raw[{"glove", v1::RAW_DIRECTION_TO_DEVICE}]), 0u) << clips[i];
    std::map<v1::TrialEventKind, int> kinds;
    for (const auto& e : k.scan.events) ++kinds[e.kind()];
    EXPECT_GE(kinds[v1::TRIAL_EVENT_DEVICE_LOST], 1) << clips[i];
    EXPECT_GE(kinds[v1::TRIAL_EVENT_DEVICE_BACK], 1) << clips[i];
    EXPECT_GE(kinds[v1::TRIAL_EVENT_GAP], 1) << clips[i];
  }
  EXPECT_EQ(complete, 2u);
  EXPECT_EQ(incomplete, 1u);

  const auto events = drain_events(*sub, 7);
  std::map<v1::SessionEvent::Kind, int> seen;
  for (const auto& e : events) ++seen[e.kind()];
  EXPECT_EQ(seen[v1::SessionEvent::SESSION_STARTED], 1);
  EXPECT_EQ(seen[v1::SessionEvent::TRIAL_STARTED], 3);
  EXPECT_GE(seen[v1::SessionEvent::TRIAL_STOPPED] + seen[v1::SessionEvent::TRIAL_INCOMPLETE], 3);
}

}  // namespace
}  // namespace graspd::e2e
