// graspd's recording host when things go wrong: a take that fails on a full disk is logged at warn (trial, file,
// reason) and the take that records again at info; a session left in clips_dir by a crash is logged at start
// with how to resume it, shown by status before any session runs, and its resume reply says what was recovered;
// a running take closed by graspd's stop says graspd stopped.
#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <filesystem>
#include <sstream>
#include <string>

#include "core/time.hpp"
#include "capture/pipeline.hpp"
#include "capture/recording_host.hpp"
#include "recorder/session_manifest.hpp"
#include "tests/support/fixture_subject.hpp"

namespace graspd::capture {
namespace {

namespace fs = std::filesystem;
namespace v1 = graspd::v1;

struct Sink final : EventSink {
  std::vector<v1::SessionEvent> session_events;
  void publish(const v1::Prediction&) override {}
  void publish(const v1::FusedFrame&) override {}
  void publish(const v1::DeviceStatus&) override {}
  void publish(const v1::SessionEvent& e) override { session_events.push_back(e); }
};

// Real files, and a switch that makes every write fail with ENOSPC, as a disk that filled does.
class FillableFileSystem final : public recorder::FileSystem {
 public:
  std::atomic<bool> full{false};

  core::Result<std::unique_ptr<recorder::FileSink>> create(const std::string& path) override {
    auto sink = recorder::PosixFileSystem::instance().create(path);
    if (!sink) return sink.error();
    return std::unique_ptr<recorder::FileSink>(std::make_unique<Sink>(std::move(*sink), full));
  }
  core::Status rename(const std::string& a, const std::string& b) override {
    return recorder::PosixFileSystem::instance().rename(a, b);
  }
  core::Status sync_dir(const std::string& d) override { return recorder::PosixFileSystem::instance().sync_dir(d); }
  core::Status remove(const std::string& p) override { return recorder::PosixFileSystem::instance().remove(p); }

 private:
  class Sink final : public recorder::FileSink {
   public:
    Sink(std::unique_ptr<recorder::FileSink> real, std::atomic<bool>& full) : real_(std::move(real)), full_(full) {}
    const std::string& path() const override { return real_->path(); }
    core::Status write(std::span<const std::uint8_t> bytes) override {
      if (full_.load()) {
        return core::make_error("write of " + std::to_string(bytes.size()) + " bytes to " + path() + ": " +
                                    recorder::errno_text(ENOSPC),
                                ENOSPC);
      }
      return real_->write(bytes);
    }
    core::Status sync() override { return real_->sync(); }
    core::Status truncate(std::uint64_t size) override { return real_->truncate(size); }
    core::Status close() override { return real_->close(); }

   private:
    std::unique_ptr<recorder::FileSink> real_;
    std::atomic<bool>& full_;
  };
};

// graspd's log (the default spdlog logger) for one test.
class SessionHostTest : public ::testing::Test {
 protected:
  void SetUp() override {
    previous_ = spdlog::default_logger();
    auto logger = std::make_shared<spdlog::logger>("test", std::make_shared<spdlog::sinks::ostream_sink_mt>(log_));
    logger->set_pattern("%l %v");
    logger->set_level(spdlog::level::info);
    spdlog::set_default_logger(logger);
    clips_ = fs::temp_directory_path() / ("graspd-session-host-" + std::to_string(::getpid()));
    fs::remove_all(clips_);
    fs::create_directories(clips_);
    auto p = Pipeline::create(sink_, subject_);
    ASSERT_TRUE(p.ok()) << p.error().message;
    pipeline_ = std::move(*p);
  }
  void TearDown() override {
    spdlog::set_default_logger(previous_);
    fs::remove_all(clips_);
  }
  RecordingHostOptions options(recorder::FileSystem* files = nullptr) const {
    RecordingHostOptions o;
    o.clips_dir = clips_.string();
    o.subject = subject_;
    o.fs = files;
    return o;
  }
  static v1::Reply send(RecordingHost& host, const v1::ClientMessage& m) {
    v1::Reply r;
    host.handle(m, r);
    return r;
  }
  static v1::ClientMessage start_message(const std::string& id, std::uint32_t attempts) {
    v1::ClientMessage m;
    auto* s = m.mutable_session_start();
    s->set_object("box");
    s->set_session_id(id);
    s->add_angles_deg(0);
    s->set_attempts(attempts);
    s->mutable_object_center()->set_x(0.1), s->mutable_object_center()->set_y(-0.4), s->mutable_object_center()->set_z(1.1);
    s->mutable_object_size()->set_x(0.06), s->mutable_object_size()->set_y(0.06), s->mutable_object_size()->set_z(0.12);
    return m;
  }
  static v1::ClientMessage start_trial() {
    v1::ClientMessage m;
    m.mutable_start_trial();
    return m;
  }
  // Frames into the running take, `n` at 10 ms steps from now.
  static void feed(RecordingHost& host, int n) {
    const core::Nanos t0 = core::monotonic_now_ns();
    for (int k = 0; k < n; ++k) {
      fusion::FusedFrame f;
      f.t_ns = t0 + k * 10 * core::kNsPerMs;
      f.wrist = {0.3, 0.0, 1.0};
      host.recorder().on_frame(f, f.t_ns);
    }
  }
  std::string log() const { return log_.str(); }

  core::Subject subject_ = graspd::testing::load_fixture_subject("S01.toml");
  Sink sink_;
  std::unique_ptr<Pipeline> pipeline_;
  fs::path clips_;
  std::ostringstream log_;
  std::shared_ptr<spdlog::logger> previous_;
};

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST_F(SessionHostTest, AFailedTakeIsLoggedAtWarnAndTheTakeThatRecordsAgainAtInfo) {
  FillableFileSystem files;
  RecordingHost host(sink_, *pipeline_, options(&files));
  ASSERT_TRUE(send(host, start_message("full", 2)).ok());
  ASSERT_TRUE(send(host, start_trial()).ok());
  files.full = true;
  feed(host, 50);  // 490 ms of frames: the writer hands them to the kernel (every 10 ms) and fails
  host.recorder().tick(core::monotonic_now_ns() + core::kNsPerSec);
  ASSERT_FALSE(host.recorder().trial_running());
  const std::string clip = (clips_ / "full" / "S01-a00-t01.clip").string();
  EXPECT_TRUE(contains(log(), "warning session full: trial S01-a00-t01 failed, file ")) << log();
  EXPECT_TRUE(contains(log(), "S01-a00-t01.clip")) << log();
  EXPECT_TRUE(contains(log(), "ENOSPC")) << log();
  EXPECT_FALSE(contains(log(), "recording again")) << log();

  files.full = false;
  const v1::Reply again = send(host, start_trial());
  ASSERT_TRUE(again.ok()) << again.error().message();
  EXPECT_EQ(again.session().trial_id(), "S01-a00-t01");  // the failed trial, retried
  EXPECT_TRUE(contains(log(), "info session full: recording again after 1 failed take: trial S01-a00-t01 into "
                              "S01-a00-t01-r2.clip"))
      << log();
  EXPECT_TRUE(contains(log(), " free in ")) << log();
}

TEST_F(SessionHostTest, ASessionLeftByACrashIsLoggedAtStartShownByStatusAndItsResumeSaysWhatWasRecovered) {
  {
    recorder::SessionRecorder rec(recorder::PosixFileSystem::instance(), nullptr);
    recorder::SessionPlan plan;
    plan.session_id = "crashed";
    plan.subject = subject_;
    plan.object = {"box", {0.1, -0.4, 1.1}, {0.06, 0.06, 0.12}};
    plan.angles_deg = {0};
    plan.attempts = 2;
    ASSERT_TRUE(rec.start(plan, (clips_ / "crashed").string(), 0));
    ASSERT_TRUE(rec.start_trial(0));
    for (int k = 0; k < 30; ++k) {
      fusion::FusedFrame f;
      f.t_ns = k * 10 * core::kNsPerMs;
      rec.on_frame(f, f.t_ns);
    }
  }  // destroyed mid-take: what kill -9 leaves (a .partial, the manifest saying "recording")

  RecordingHost host(sink_, *pipeline_, options());
  EXPECT_TRUE(contains(log(), "warning session crashed in " + (clips_ / "crashed").string() + " is waiting: left active"))
      << log();
  EXPECT_TRUE(contains(log(), "take S01-a00-t01.clip interrupted mid-trial")) << log();
  EXPECT_TRUE(contains(log(), "resume it with `graspctl session resume --daemon crashed`")) << log();

  v1::ClientMessage status;
  status.mutable_session_status();
  const v1::Reply s = send(host, status);
  ASSERT_TRUE(s.ok());
  EXPECT_FALSE(s.session().active());
  EXPECT_EQ(s.session().session_id(), "crashed");
  EXPECT_EQ(s.session().clips_total(), 2u);
  EXPECT_TRUE(contains(s.session().last_message(), "interrupted session waiting")) << s.session().last_message();
  v1::ServerStatus server;
  host.fill_status(server);
  EXPECT_EQ(server.session().session_id(), "crashed");

  v1::ClientMessage resume;
  resume.mutable_session_resume()->set_session_id("crashed");
  const v1::Reply r = send(host, resume);
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_TRUE(r.session().active());
  EXPECT_TRUE(contains(r.session().last_message(), "take S01-a00-t01.clip interrupted, recovered "))
      << r.session().last_message();
  EXPECT_FALSE(contains(r.session().last_message(), "waiting")) << r.session().last_message();
}

TEST_F(SessionHostTest, ATakeRunningWhenGraspdStopsSaysGraspdStopped) {
  {
    RecordingHost host(sink_, *pipeline_, options());
    ASSERT_TRUE(send(host, start_message("stopped", 2)).ok());
    ASSERT_TRUE(send(host, start_trial()).ok());
    feed(host, 10);
  }
  auto m = recorder::load_manifest((clips_ / "stopped").string());
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_EQ(m->state, "suspended");
  EXPECT_EQ(m->trials[0].status, "pending");
  EXPECT_TRUE(contains(m->trials[0].message, "interrupted: graspd stopped")) << m->trials[0].message;
}

}  // namespace
}  // namespace graspd::capture
