// kill -9 of a recording process mid-trial: `graspctl clip recover` (its implementation) makes a final clip that loses at most the
// last 100 ms of frames, and every frame it keeps is intact.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/mman.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <thread>

#include "core/time.hpp"
#include "recorder/clip_reader.hpp"
#include "tests/e2e/recorder/e2e_util.hpp"
#include "tests/unit/recorder/clip_fixtures.hpp"

extern char** environ;

namespace graspd::recorder {
namespace {

using namespace testing;

struct Progress {
  std::atomic<std::int64_t> frames;
  std::atomic<std::int64_t> last_t_ns;
};

// Reads the helper's progress file (a MAP_SHARED page, so it is current even after the helper is dead).
struct ProgressView {
  explicit ProgressView(const std::string& path) {
    for (int i = 0; i < 500 && fd < 0; ++i) {
      fd = ::open(path.c_str(), O_RDONLY);
      if (fd < 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  ~ProgressView() {
    if (map) ::munmap(map, sizeof(Progress));
    if (fd >= 0) ::close(fd);
  }
  const Progress* get() {
    if (!map && fd >= 0 && ::lseek(fd, 0, SEEK_END) >= static_cast<off_t>(sizeof(Progress))) {
      void* m = ::mmap(nullptr, sizeof(Progress), PROT_READ, MAP_SHARED, fd, 0);
      if (m != MAP_FAILED) map = m;
    }
    return static_cast<const Progress*>(map);
  }
  int fd = -1;
  void* map = nullptr;
};

void kill_mid_trial_then_recover(std::int64_t kill_after_frames) {
  TempDir dir;
  const std::string progress_path = dir.file("progress");
  const std::string name = "S01-a30-t04";
  std::string helper = RECORDER_CRASH_WRITER;
  std::vector<std::string> args = {helper, dir.path(), name, progress_path, "1000"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  ASSERT_EQ(::posix_spawn(&pid, helper.c_str(), nullptr, nullptr, argv.data(), environ), 0);

  ProgressView progress(progress_path);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::chrono::steady_clock::now() < deadline &&
         !(progress.get() && progress.get()->frames.load() >= kill_after_frames)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "the helper must have died of the kill";
  ASSERT_TRUE(progress.get()) << "helper never started";
  const std::int64_t attempted = progress.get()->frames.load();
  const std::int64_t last_t_ns = progress.get()->last_t_ns.load();
  ASSERT_GE(attempted, kill_after_frames) << "helper too slow to reach the kill point in 20 s";

  const std::string partial = dir.file(name + ".clip.partial");
  const e2e::Run verify = e2e::verify(partial);
  EXPECT_TRUE(verify.exit_code == 2 || verify.exit_code == 1) << verify.output;
  const e2e::Run recover = e2e::recover(partial);
  ASSERT_EQ(recover.exit_code, 0) << recover.output;
  EXPECT_FALSE(file_exists(partial));
  const e2e::Run verify_final = e2e::verify(dir.file(name + ".clip"));
  EXPECT_EQ(verify_final.exit_code, 0) << verify_final.output;

  auto data = read_whole_file(dir.file(name + ".clip"));
  ASSERT_TRUE(data);
  std::uint64_t i = 0;
  bool intact = true;
  ScanVisitors v;
  v.on_frame = [&](const v1::ClipFrame& f, std::uint64_t) {
    intact = intact && f.SerializeAsString() == make_frame(i, f.t_ns()).SerializeAsString();
    ++i;
  };
  const ClipScan scan = scan_clip(*data, v);
  ASSERT_TRUE(scan.complete());
  EXPECT_EQ(scan.footer->status(), v1::CLIP_STATUS_INCOMPLETE);
  EXPECT_TRUE(intact) << "every recovered frame is the frame that was written";
  // With no frame on disk yet, what was lost is everything since the clip opened.
  const std::int64_t kept_until_ns = scan.index.frame_count() > 0 ? scan.last_frame_ns : scan.header->start_host_ns();
  const std::int64_t lost_ns = last_t_ns - kept_until_ns;
  std::printf("kill -9 after %lld frames: recovered %llu, lost the last %.1f ms\n",
              static_cast<long long>(attempted), static_cast<unsigned long long>(scan.index.frame_count()),
              static_cast<double>(lost_ns) / 1e6);
  EXPECT_LE(lost_ns, 100 * core::kNsPerMs) << "recovered " << scan.index.frame_count() << " of " << attempted
                                           << " frames; lost the last " << static_cast<double>(lost_ns) / 1e6 << " ms";
  EXPECT_GE(lost_ns, 0);
  ::testing::Test::RecordProperty("lost_ms", std::to_string(static_cast<double>(lost_ns) / 1e6));
}

TEST(KillRecover, KillNineAfterHalfASecondLosesAtMost100ms) { kill_mid_trial_then_recover(500); }
TEST(KillRecover, KillNineAfterOneSecondLosesAtMost100ms) { kill_mid_trial_then_recover(1037); }
TEST(KillRecover, KillNineRightAfterStartLosesAtMost100ms) { kill_mid_trial_then_recover(3); }

}  // namespace
}  // namespace graspd::recorder
