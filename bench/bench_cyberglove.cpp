// CyberGlove decode throughput (bytes/s) for long captures: a 22-sensor stream with timestamps (the issue's
// target: >= 200 MB/s on one core), with timestamp + status, with garbage, and the CyberGlove III hires stream.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "drivers/cyberglove/codec.hpp"

namespace cg = graspd::drivers::cyberglove;

namespace {

std::vector<std::uint8_t> make_stream(const cg::RecordFormat& f, std::size_t records, int garbage_every) {
  std::mt19937 rng(42);
  std::vector<std::uint8_t> out;
  for (std::size_t i = 0; i < records; ++i) {
    cg::RecordSpec s;
    for (int k = 0; k < f.sensors; ++k) s.raw.push_back(static_cast<std::uint16_t>(1 + rng() % (f.hires ? 4094 : 255)));
    if (f.timestamp) s.ticks = static_cast<std::uint32_t>(i * 1152);
    if (f.status) s.status = cg::GloveStatus{true, false, true};
    cg::encode_record(out, f, s);
    if (garbage_every > 0 && i % static_cast<std::size_t>(garbage_every) == 0) {
      for (int g = 0; g < 5; ++g) out.push_back(static_cast<std::uint8_t>(rng()));
    }
  }
  return out;
}

void decode(benchmark::State& state, const cg::RecordFormat& f, int garbage_every) {
  const auto bytes = make_stream(f, 40'000, garbage_every);
  std::uint64_t records = 0;
  for (auto _ : state) {
    cg::Decoder dec(f);
    cg::Event ev;
    std::span<const std::uint8_t> in(bytes);
    while (true) {
      in = in.subspan(dec.next(in, ev));
      if (ev.kind == cg::EventKind::none) break;
      benchmark::DoNotOptimize(ev.record.raw[0]);
    }
    records += dec.counters().records;
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes.size()));
  state.counters["records/s"] = benchmark::Counter(static_cast<double>(records), benchmark::Counter::kIsRate);
}

void BM_Decode22Timestamp(benchmark::State& s) { decode(s, {22, true, false, false}, 0); }
void BM_Decode22TimestampStatus(benchmark::State& s) { decode(s, {22, true, true, false}, 0); }
void BM_Decode18Plain(benchmark::State& s) { decode(s, {18, false, false, false}, 0); }
void BM_Decode22TimestampGarbage(benchmark::State& s) { decode(s, {22, true, false, false}, 10); }
void BM_DecodeHires(benchmark::State& s) { decode(s, {22, false, false, true}, 0); }

}  // namespace

BENCHMARK(BM_Decode22Timestamp);
BENCHMARK(BM_Decode22TimestampStatus);
BENCHMARK(BM_Decode18Plain);
BENCHMARK(BM_Decode22TimestampGarbage);
BENCHMARK(BM_DecodeHires);
BENCHMARK_MAIN();
