// Fusion cost per frame (target ≤ 2 µs): clocks, exoskeleton history, arm kinematics, hand model and cf.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <string>

#include "core/hand_model.hpp"
#include "core/kinematics.hpp"
#include "core/samples.hpp"
#include "core/subject.hpp"
#include "fusion/clock.hpp"
#include "fusion/fuser.hpp"

namespace {

using namespace graspd;
using core::Nanos;

// The fixture subject, found from this file's own path (the bench target has no source-dir definition).
core::Subject load() {
  std::string root = __FILE__;
  root = root.substr(0, root.rfind("bench/bench_fusion.cpp"));
  auto s = core::load_subject(root + "tests/fixtures/subjects/S01.toml");
  if (!s) {
    std::fprintf(stderr, "bench_fusion: %s\n", s.error().message.c_str());
    std::abort();
  }
  return *s;
}

core::ExoSample exo(const core::Subject& s, std::int64_t k) {
  core::ExoSample e;
  e.counter = static_cast<std::uint16_t>(k);
  e.device_ns = k * (core::kNsPerSec / 120);
  e.host_ns = 1'000 * core::kNsPerSec + e.device_ns + (k * 7919 % 4000 - 2000) * 1000;  // ±2 ms jitter
  e.channels = 7;
  for (std::size_t c = 0; c < 7; ++c) {
    e.raw[c] = static_cast<std::uint16_t>(s.exo.offset[c] + 300.0 * std::sin(0.01 * static_cast<double>(k) + c));
  }
  return e;
}

core::GloveSample glove(const core::Subject& s, std::int64_t k) {
  core::GloveSample g;
  g.device_ns = core::glove_ticks_to_ns(k * 1152);  // 100 Hz of ticks
  g.host_ns = 1'000 * core::kNsPerSec + *g.device_ns + (k * 104729 % 4000 - 2000) * 1000;
  g.sensors = 22;
  const double c = 0.5 + 0.5 * std::sin(0.02 * static_cast<double>(k));
  for (std::size_t i = 0; i < 22; ++i) {
    g.raw[i] = static_cast<std::uint16_t>(s.glove.flat_raw[i] + c * (s.glove.fist_raw[i] - s.glove.flat_raw[i]));
  }
  return g;
}

// The whole per-glove-frame path in steady state: 1.2 exoskeleton samples (120 Hz vs 100 Hz) through their clock
// and history, the glove sample through its clock and the hand model, and one fused frame out.
void BM_FusePerGloveFrame(benchmark::State& state) {
  const core::Subject s = load();
  fusion::FuserOptions o;
  o.max_delay_ns = 50 * core::kNsPerMs;
  auto fuser = fusion::Fuser::create(s, o);
  std::vector<fusion::FusedFrame> out;
  out.reserve(16);
  std::int64_t g = 0, e = 0;
  for (auto _ : state) {
    const core::GloveSample gs = glove(s, g);
    while (e * 10 <= g * 12) {  // exoskeleton samples up to and just past the glove's time
      const core::ExoSample es = exo(s, e++);
      fuser->add_exo(es);
      fuser->poll(es.host_ns, out);
    }
    fuser->add_glove(gs);
    fuser->poll(gs.host_ns, out);
    benchmark::DoNotOptimize(out.data());
    out.clear();
    ++g;
  }
  state.counters["stale"] = static_cast<double>(fuser->stats().stale_frames);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_FusePerGloveFrame);

// The pure fusion step alone: history lookup, forward kinematics, hand keypoints, cf.
void BM_FuseAt(benchmark::State& state) {
  const core::Subject s = load();
  auto fuser = fusion::Fuser::create(s);
  for (std::int64_t k = 0; k < 600; ++k) fuser->add_exo(exo(s, k));
  const core::Handshape h = fuser->hand_model().handshape(glove(s, 3).values());
  Nanos t = 1'001 * core::kNsPerSec;
  for (auto _ : state) {
    benchmark::DoNotOptimize(fuser->fuse(t, h));
    t += 10 * core::kNsPerMs;
    if (t > 1'004 * core::kNsPerSec) t = 1'001 * core::kNsPerSec;
  }
}
BENCHMARK(BM_FuseAt);

void BM_ArmForwardKinematics(benchmark::State& state) {
  const core::Subject s = load();
  const core::ArmAngles a = core::arm_angles(s.exo, exo(s, 17).values());
  for (auto _ : state) benchmark::DoNotOptimize(core::arm_forward_kinematics(s.arm, s.hand, a));
}
BENCHMARK(BM_ArmForwardKinematics);

void BM_HandModel(benchmark::State& state) {
  const core::Subject s = load();
  auto m = core::HandModel::create(s);
  const core::GloveSample g = glove(s, 40);
  const core::WristFrame w;
  for (auto _ : state) {
    const core::Handshape h = m->handshape(g.values());
    const core::HandKeypoints k = core::hand_keypoints(h, s.arm.hand_m, w);
    benchmark::DoNotOptimize(m->convergence_factor(h));
    benchmark::DoNotOptimize(k);
  }
}
BENCHMARK(BM_HandModel);

void BM_DeviceClockUpdate(benchmark::State& state) {
  fusion::DeviceClock clock;
  std::int64_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(clock.update(k * 10'000'000, 5'000'000'000 + k * 10'000'000 + (k * 7919 % 4000) * 1000));
    ++k;
  }
}
BENCHMARK(BM_DeviceClockUpdate);

}  // namespace

BENCHMARK_MAIN();
