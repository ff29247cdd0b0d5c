// Recorder benchmarks: 10 minutes of capture (CyberGlove and Gypsy raw chunks at 1 kHz each, plus a fused frame
// per millisecond) through the real ClipWriter to a temp dir with the real fsync cadence; then the clip is read
// back to prove no frame was lost. Reports bytes written per second of capture and the append latency tail.
//   bench_recorder --benchmark_filter=TenMinutes
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/time.hpp"
#include "recorder/clip_reader.hpp"
#include "recorder/clip_writer.hpp"

namespace rec = graspd::recorder;
namespace v1 = graspd::v1;
using graspd::core::Nanos;

namespace {

v1::ClipFrame frame(std::uint64_t i, Nanos t) {
  v1::ClipFrame f;
  f.set_t_ns(t);
  const double x = static_cast<double>(i) * 1e-4;
  for (int k = 0; k < 3; ++k) {
    f.add_shoulder(0.1 * k);
    f.add_elbow(0.2 * k + x);
    f.add_wrist(0.3 * k + 2 * x);
  }
  for (int k = 0; k < 15; ++k) f.add_fingertips(0.01 * k + x);
  for (int k = 0; k < 9; ++k) f.add_palm(0.02 * k + x);
  for (int k = 0; k < 22; ++k) f.add_hand_rad(0.05 * k + x);
  f.set_cf(0.5);
  return f;
}

v1::RawChunk raw(v1::ClipDevice device, std::uint64_t i, Nanos t) {
  v1::RawChunk r;
  r.set_device(device);
  r.set_direction(v1::RAW_DIRECTION_FROM_DEVICE);
  r.set_host_ns(t);
  // A 22-sensor CyberGlove record with timestamp and status (29 bytes); a 7-channel Gypsy serial frame (24).
  std::string bytes(device == v1::CLIP_DEVICE_CYBERGLOVE ? 29 : 24, '\0');
  for (std::size_t k = 0; k < bytes.size(); ++k) bytes[k] = static_cast<char>((i + k * 13) & 0xFF);
  r.set_data(bytes);
  return r;
}

struct TempDir {
  std::string path;
  TempDir() {
    char tmpl[] = "/tmp/graspd-bench-recorder-XXXXXX";
    if (::mkdtemp(tmpl) == nullptr) throw std::runtime_error("mkdtemp");
    path = tmpl;
  }
  ~TempDir() { std::filesystem::remove_all(path); }
};

void BM_TenMinutesBothDevices1kHz(benchmark::State& state) {
  const std::uint64_t frames = static_cast<std::uint64_t>(state.range(0)) * 1000;
  for (auto _ : state) {
    TempDir dir;
    auto w = rec::ClipWriter::open(rec::PosixFileSystem::instance(), dir.path, "bench", v1::ClipHeader{}, 0);
    if (!w) throw std::runtime_error(w.error().message);
    std::vector<Nanos> append_ns;
    append_ns.reserve(frames);
    const auto start = std::chrono::steady_clock::now();
    for (std::uint64_t i = 0; i < frames; ++i) {
      const Nanos t = static_cast<Nanos>(i) * graspd::core::kNsPerMs;  // capture time: 1 kHz
      const Nanos a = graspd::core::monotonic_now_ns();
      auto st = (*w)->append_raw(raw(v1::CLIP_DEVICE_CYBERGLOVE, i, t), t);
      if (st) st = (*w)->append_raw(raw(v1::CLIP_DEVICE_GYPSY, i, t), t);
      if (st) st = (*w)->append_frame(frame(i, t), t);
      if (!st) throw std::runtime_error(st.error().message);
      append_ns.push_back(graspd::core::monotonic_now_ns() - a);
    }
    auto path = (*w)->finish(v1::CLIP_STATUS_COMPLETE, "", static_cast<Nanos>(frames) * graspd::core::kNsPerMs);
    if (!path) throw std::runtime_error(path.error().message);
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const std::uint64_t bytes = std::filesystem::file_size(*path);
    const std::uint64_t syncs = (*w)->syncs();

    auto data = rec::read_whole_file(*path);
    if (!data) throw std::runtime_error(data.error().message);
    const rec::ClipScan scan = rec::scan_clip(*data);
    if (!scan.complete() || scan.index.frame_count() != frames || scan.index.raw_count() != 2 * frames) {
      state.SkipWithError("frames lost: the clip read back does not hold every frame");
      return;
    }
    std::sort(append_ns.begin(), append_ns.end());
    const double capture_s = static_cast<double>(frames) / 1000.0;
    state.counters["capture_s"] = capture_s;
    state.counters["frames_read_back"] = static_cast<double>(scan.index.frame_count());
    state.counters["raw_read_back"] = static_cast<double>(scan.index.raw_count());
    state.counters["frames_lost"] = static_cast<double>(frames - scan.index.frame_count());
    state.counters["clip_MB"] = static_cast<double>(bytes) / 1e6;
    state.counters["bytes_per_capture_s"] = static_cast<double>(bytes) / capture_s;
    state.counters["realtime_x"] = capture_s / wall_s;
    state.counters["fsyncs"] = static_cast<double>(syncs);
    state.counters["append_p50_us"] = static_cast<double>(append_ns[append_ns.size() / 2]) / 1e3;
    state.counters["append_p99_us"] = static_cast<double>(append_ns[append_ns.size() * 99 / 100]) / 1e3;
    state.counters["append_max_us"] = static_cast<double>(append_ns.back()) / 1e3;
  }
}
BENCHMARK(BM_TenMinutesBothDevices1kHz)->Arg(600)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

// Steady-state cost of one millisecond of capture (2 raw chunks + 1 frame), fsync cadence included.
void BM_AppendOneMillisecond(benchmark::State& state) {
  TempDir dir;
  auto w = rec::ClipWriter::open(rec::PosixFileSystem::instance(), dir.path, "bench", v1::ClipHeader{}, 0);
  if (!w) throw std::runtime_error(w.error().message);
  std::uint64_t i = 0;
  for (auto _ : state) {
    const Nanos t = static_cast<Nanos>(i) * graspd::core::kNsPerMs;
    auto st = (*w)->append_raw(raw(v1::CLIP_DEVICE_CYBERGLOVE, i, t), t);
    if (st) st = (*w)->append_raw(raw(v1::CLIP_DEVICE_GYPSY, i, t), t);
    if (st) st = (*w)->append_frame(frame(i, t), t);
    if (!st) throw std::runtime_error(st.error().message);
    ++i;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(i));
}
BENCHMARK(BM_AppendOneMillisecond);

}  // namespace

BENCHMARK_MAIN();
