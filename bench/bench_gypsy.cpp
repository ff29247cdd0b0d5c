// Decode throughput of the Gypsy codec: the serial decoder on a clean 18-channel stream and on a stream with
// garbage and CRC failures, and the CAN reassembler on the 18-channel frame set. Not part of the test run.
#include <benchmark/benchmark.h>

#include <vector>

#include "drivers/gypsy/codec.hpp"

namespace gy = graspd::drivers::gypsy;

namespace {

gy::Frame frame(int k, int channels) {
  gy::Frame f;
  f.counter = static_cast<std::uint16_t>(k);
  f.channel_count = static_cast<std::uint8_t>(channels);
  for (int i = 0; i < channels; ++i) f.channels[i] = static_cast<std::uint16_t>((k * 31 + i * 223) % 4096);
  return f;
}

std::vector<std::uint8_t> serial_stream(int frames, int channels, bool damaged) {
  std::vector<std::uint8_t> out;
  for (int k = 0; k < frames; ++k) {
    std::vector<std::uint8_t> b = gy::encode_serial(frame(k, channels));
    if (damaged && k % 10 == 3) b[8] ^= 0x01;                        // CRC failure
    if (damaged && k % 10 == 7) out.insert(out.end(), {0x47, 0x00, 0x59, 0x47, 0x59, 0x09});  // garbage
    out.insert(out.end(), b.begin(), b.end());
  }
  return out;
}

void run_serial(benchmark::State& state, bool damaged) {
  const std::vector<std::uint8_t> stream = serial_stream(1000, 18, damaged);
  const std::size_t chunk = static_cast<std::size_t>(state.range(0));
  std::uint64_t frames = 0;
  for (auto _ : state) {
    gy::SerialDecoder dec;
    for (std::size_t i = 0; i < stream.size(); i += chunk) {
      dec.feed(std::span<const std::uint8_t>(stream.data() + i, std::min(chunk, stream.size() - i)),
               [&](const gy::Frame& f, std::uint32_t) { benchmark::DoNotOptimize(f.channels[0]); ++frames; });
    }
    dec.finish();
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * stream.size()));
  state.counters["frames/s"] = benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
}

void BM_SerialDecodeClean18(benchmark::State& state) { run_serial(state, false); }
void BM_SerialDecodeDamaged18(benchmark::State& state) { run_serial(state, true); }
BENCHMARK(BM_SerialDecodeClean18)->Arg(1)->Arg(64)->Arg(4096);
BENCHMARK(BM_SerialDecodeDamaged18)->Arg(64);

void BM_CanReassemble18(benchmark::State& state) {
  std::vector<gy::CanRecord> recs;
  for (int k = 0; k < 1000; ++k) {
    for (const auto& r : gy::encode_can(frame(k, 18), gy::kDefaultCanBaseId)) recs.push_back(r);
  }
  std::uint64_t frames = 0;
  for (auto _ : state) {
    gy::CanReassembler reasm(gy::CanConfig{gy::kDefaultCanBaseId, 18});
    gy::Frame f;
    for (const auto& r : recs) frames += reasm.feed(r, f).frame ? 1 : 0;
    benchmark::DoNotOptimize(f.channels[0]);
  }
  state.counters["frames/s"] = benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
  state.counters["can_frames/s"] =
      benchmark::Counter(static_cast<double>(state.iterations() * recs.size()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_CanReassemble18);

}  // namespace

BENCHMARK_MAIN();
