// Move-tree benchmarks: query latency p50/p99 against tree size (KD-tree and brute force side by side, one
// thread; the blend method's live update), build time, load time and memory, on synthetic clustered tags (random-walk arms, see synthetic.hpp).
// Run: build-matcher/bench/bench_matcher (configure with -DGRASPD_BENCH=ON); figures in bench/RESULTS.md.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <time.h>
#include <unistd.h>

#include "matcher/live_matcher.hpp"
#include "matcher/move_tree.hpp"
#include "matcher/synthetic.hpp"

namespace {

using namespace graspd::matcher;
using Clock = std::chrono::steady_clock;

struct Fixture {
  std::unique_ptr<MoveTree> tree;
  std::vector<MatchQuery> queries;   // tracking
  std::vector<MatchQuery> mixed;
  double build_s = 0.0;
};

const ObjectBox kBox{{0.4, 0.0, 0.9}, {0.08, 0.08, 0.2}};

// Queries that follow the data: the arm components of a random tag with 10% noise. "tracking" puts the wrist
// where that tag's hand state belongs (far while open, near while closing, inside when closed), as a live arm
// does; "mixed" puts it far, near or inside at random regardless of the arm (a third fall back).
// "in_order" walks the tags as they were made (clip after clip, frame after frame), as a live arm moves.
std::vector<MatchQuery> make_queries(const std::vector<Tag>& tags, std::size_t n, std::uint64_t seed, bool tracking,
                                     bool in_order = false) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<std::size_t> pick(0, tags.size() - 1);
  std::vector<MatchQuery> q;
  const double ks[] = {3.0, 1.3, 0.5};
  const std::size_t start = pick(rng);
  for (std::size_t i = 0; i < n; ++i) {
    const Tag& t = in_order ? tags[(start + i) % tags.size()] : tags[pick(rng)];
    double k = ks[i % 3];
    if (tracking) k = t.cf > 0.5 ? 3.0 : (t.cf >= 0.2 ? 1.3 : (t.cf <= 0.1 ? 0.5 : 1.3));
    q.push_back({perturbed_arm(rng, t, 0.1), {0.4 + k * 0.04, 0.0, 0.9 + k * 0.1}, kBox});
  }
  return q;
}

Fixture& fixture(std::size_t n) {
  static std::map<std::size_t, Fixture> cache;
  auto it = cache.find(n);
  if (it != cache.end()) return it->second;
  Fixture f;
  std::vector<Tag> tags = synthetic_tags(n, 42 + n);
  f.queries = make_queries(tags, 4000, 7, true);
  f.mixed = make_queries(tags, 4000, 7, false);
  const auto t0 = Clock::now();
  auto t = MoveTree::build(std::move(tags));
  f.build_s = std::chrono::duration<double>(Clock::now() - t0).count();
  if (!t) {
    std::fprintf(stderr, "build failed: %s\n", t.error().message.c_str());
    std::abort();
  }
  f.tree = std::make_unique<MoveTree>(std::move(t.value()));
  return cache.emplace(n, std::move(f)).first->second;
}

// This thread's CPU time: on a shared machine wall time also counts other processes' turns on the core.
double thread_cpu_us() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) * 1e-3;
}

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size())))];
}

// Times each query on its own; counters are in microseconds.
template <class Query>
void latency(benchmark::State& state, std::size_t n, std::size_t count, Query&& query) {
  Fixture& f = fixture(n);
  const std::vector<MatchQuery>& queries = state.range(1) ? f.mixed : f.queries;
  std::vector<double> us, cpu;
  std::size_t fallbacks = 0;
  for (auto _ : state) {
    us.clear();
    cpu.clear();
    for (std::size_t i = 0; i < count; ++i) {
      const MatchQuery& q = queries[i % queries.size()];
      const double c0 = thread_cpu_us();
      const auto t0 = Clock::now();
      const MatchAnswer a = query(*f.tree, q);
      const auto t1 = Clock::now();
      const double c1 = thread_cpu_us();
      benchmark::DoNotOptimize(a);
      fallbacks += a.fallback;
      us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      cpu.push_back(c1 - c0);
    }
  }
  double sum = 0;
  for (double u : us) sum += u;
  state.counters["tags"] = static_cast<double>(n);
  state.counters["p50_us"] = percentile(us, 0.50);
  state.counters["p99_us"] = percentile(us, 0.99);
  state.counters["mean_us"] = sum / static_cast<double>(us.size());
  state.counters["cpu_p50_us"] = percentile(cpu, 0.50);
  state.counters["cpu_p99_us"] = percentile(cpu, 0.99);
  state.counters["fallback_pct"] = 100.0 * static_cast<double>(fallbacks) / static_cast<double>(us.size() * state.iterations());
}

void BM_QueryKdTree(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  latency(state, n, 20000, [](const MoveTree& t, const MatchQuery& q) { return t.match(q); });
}

void BM_QueryBruteForce(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const std::size_t count = n >= 1'000'000 ? 150 : (n >= 100'000 ? 1000 : 5000);
  latency(state, n, count, [](const MoveTree& t, const MatchQuery& q) {
    return t.match_brute_force(t.feature_of(q.arm), t.zone_of(q), t.params().default_threshold);
  });
}

// The blend method as graspd runs it: a LiveMatcher on a tree loaded from its file (handshapes read with pread),
// fed queries as consecutive frames 10 ms apart; each update timed on its own. range(1) = 0: the tracking queries
// (each near a random tag: a worst case, every frame a jump); 1: queries that walk the tags in order, as a live arm
// does (the followed clip and the handshape cache then work as in graspd). range(2) = 1: the paper's rule instead,
// through the same LiveMatcher (its hysteresis, blending and handshape reads), for comparison.
void BM_QueryBlend(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const bool in_order = state.range(1) != 0;
  const bool paper = state.range(2) != 0;  // the paper's rule through the same LiveMatcher, for comparison
  static std::map<std::size_t, std::shared_ptr<const MoveTree>> trees;
  static std::map<std::size_t, std::vector<MatchQuery>> queries;
  if (!trees.count(n)) {
    SyntheticParams sp;
    sp.object = kBox;
    std::vector<Tag> tags = synthetic_tags(n, 42 + n, sp);
    queries[n] = make_queries(tags, 4000, 7, true);
    queries[n + 1] = make_queries(tags, 4000, 7, true, true);
    TreeParams tp;
    tp.method = MatchMethod::blend;
    auto built = MoveTree::build(std::move(tags), tp);
    const std::string path = (std::filesystem::temp_directory_path() /
                              ("graspd-bench-blend-" + std::to_string(::getpid()) + "-" + std::to_string(n) + ".tree")).string();
    if (!built || !built->save(path)) std::abort();
    auto loaded = MoveTree::load(path, Verify::full);
    std::filesystem::remove(path);
    if (!loaded) std::abort();
    trees[n] = std::make_shared<const MoveTree>(std::move(loaded.value()));
  }
  LiveParams lp;
  if (paper) lp.method = MatchMethod::paper;
  LiveMatcher live(trees[n], lp);
  const std::vector<MatchQuery>& qs = queries[n + (in_order ? 1 : 0)];
  std::vector<double> us, cpu;
  std::int64_t t_ns = 0;
  for (auto _ : state) {
    us.clear();
    cpu.clear();
    for (std::size_t i = 0; i < 20000; ++i) {
      const MatchQuery& q = qs[i % qs.size()];
      const double c0 = thread_cpu_us();
      const auto t0 = Clock::now();
      const Prediction p = live.update({q.arm, q.effector_m, q.object, t_ns += 10'000'000});
      const auto t1 = Clock::now();
      const double c1 = thread_cpu_us();
      benchmark::DoNotOptimize(p);
      us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      cpu.push_back(c1 - c0);
    }
  }
  state.counters["tags"] = static_cast<double>(trees[n]->size());
  state.counters["p50_us"] = percentile(us, 0.50);
  state.counters["p99_us"] = percentile(us, 0.99);
  state.counters["cpu_p50_us"] = percentile(cpu, 0.50);
  state.counters["cpu_p99_us"] = percentile(cpu, 0.99);
}

void BM_Build(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  Fixture& f = fixture(n);
  for (auto _ : state) benchmark::DoNotOptimize(f.tree->size());
  state.counters["tags"] = static_cast<double>(n);
  state.counters["build_s"] = f.build_s;  // sort, features, all KD indexes, layout (tags already in memory)
  const TreeStats s = f.tree->stats();
  state.counters["file_MB"] = static_cast<double>(s.file_bytes) / 1e6;
  state.counters["index_MB"] = static_cast<double>(s.index_bytes) / 1e6;
}

void BM_Load(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const bool full = state.range(1) != 0;
  Fixture& f = fixture(n);
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("graspd-bench-" + std::to_string(::getpid()) + "-" + std::to_string(n) + ".tree")).string();
  if (auto st = f.tree->save(path); !st) std::abort();
  std::vector<double> ms;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    auto t = MoveTree::load(path, full ? Verify::full : Verify::structure);
    // The first query touches the mapped pages it needs: part of being ready.
    const MatchAnswer a = t->match(f.queries[0]);
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    benchmark::DoNotOptimize(a);
  }
  std::filesystem::remove(path);
  state.counters["tags"] = static_cast<double>(n);
  state.counters["load_ms_p50"] = percentile(ms, 0.5);
  state.counters["load_ms_max"] = *std::max_element(ms.begin(), ms.end());
}

}  // namespace

BENCHMARK(BM_Build)->Arg(1000)->Arg(10000)->Arg(100000)->Arg(1000000)->Iterations(1)->Unit(benchmark::kMillisecond);
// Second argument: 0 = tracking queries, 1 = mixed zones.
BENCHMARK(BM_QueryKdTree)->ArgsProduct({{1000, 10000, 100000, 1000000}, {0, 1}})->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_QueryBruteForce)->ArgsProduct({{1000, 10000, 100000, 1000000}, {0, 1}})->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_QueryBlend)->ArgsProduct({{10000, 100000, 1000000}, {0, 1}, {0, 1}})->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Load)->Args({100000, 0})->Args({1000000, 0})->Args({1000000, 1})->Iterations(5)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
