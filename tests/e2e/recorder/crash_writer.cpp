// Test helper for the kill -9 test: records a clip of synthetic 1 kHz frames (plus both devices' raw chunks)
// through the real ClipWriter until it is killed. Before each append it stores, in a shared 16-byte progress
// file, the count and host time of the frame it is about to write, so the test knows what a kill could lose.
// Usage: recorder_crash_writer DIR NAME PROGRESS_FILE [RATE_HZ]
#include <fcntl.h>
#include <sys/mman.h>
#include <time.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "core/time.hpp"
#include "recorder/clip_writer.hpp"
#include "tests/unit/recorder/clip_fixtures.hpp"

namespace rec = graspd::recorder;
using graspd::core::Nanos;

struct Progress {
  std::atomic<std::int64_t> frames;     // frames about to be appended, this one included
  std::atomic<std::int64_t> last_t_ns;  // host time of the frame about to be appended
};

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: %s DIR NAME PROGRESS_FILE [RATE_HZ]\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1], name = argv[2];
  const long rate = argc > 4 ? std::atol(argv[4]) : 1000;
  const int fd = ::open(argv[3], O_RDWR | O_CREAT | O_TRUNC, 0644);
  if (fd < 0 || ::ftruncate(fd, sizeof(Progress)) != 0) return 3;
  void* map = ::mmap(nullptr, sizeof(Progress), PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  if (map == MAP_FAILED) return 3;
  auto* progress = static_cast<Progress*>(map);

  Nanos now = graspd::core::monotonic_now_ns();
  auto writer = rec::ClipWriter::open(rec::PosixFileSystem::instance(), dir, name,
                                      rec::testing::make_header(name, now), now);
  if (!writer) {
    std::fprintf(stderr, "%s\n", writer.error().message.c_str());
    return 4;
  }
  const Nanos period = graspd::core::kNsPerSec / rate;
  timespec next{};
  ::clock_gettime(CLOCK_MONOTONIC, &next);
  for (std::uint64_t i = 0;; ++i) {
    next.tv_nsec += period;
    while (next.tv_nsec >= graspd::core::kNsPerSec) {
      next.tv_nsec -= graspd::core::kNsPerSec;
      ++next.tv_sec;
    }
    ::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
    now = graspd::core::monotonic_now_ns();
    progress->last_t_ns.store(now);
    progress->frames.store(static_cast<std::int64_t>(i + 1));
    auto st = (*writer)->append_raw(rec::testing::make_raw(graspd::v1::CLIP_DEVICE_CYBERGLOVE, i, now), now);
    if (st) st = (*writer)->append_raw(rec::testing::make_raw(graspd::v1::CLIP_DEVICE_GYPSY, i, now), now);
    if (st) st = (*writer)->append_frame(rec::testing::make_frame(i, now), now);
    if (!st) {
      std::fprintf(stderr, "%s\n", st.error().message.c_str());
      return 5;
    }
  }
}
