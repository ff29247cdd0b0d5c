// libFuzzer target for the Gypsy codec. Byte 0 picks the mode (bit0: 0 = serial decoder, 1 = CAN reassembler),
// byte 1 the serial chunk size or the CAN channel count; the rest is the stream. Invariants are checked with
// __builtin_trap so any violation is a crash.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "drivers/gypsy/codec.hpp"

namespace gy = graspd::drivers::gypsy;

namespace {

void require(bool ok) {
  if (!ok) __builtin_trap();
}

struct SerialRun {
  std::vector<gy::Frame> frames;
  gy::SerialStats stats;
  std::uint64_t gaps = 0;
};

SerialRun decode(std::span<const std::uint8_t> in, std::size_t chunk) {
  gy::SerialDecoder dec;
  SerialRun run;
  for (std::size_t i = 0; i < in.size(); i += chunk) {
    dec.feed(in.subspan(i, std::min(chunk, in.size() - i)), [&](const gy::Frame& f, std::uint32_t lost) {
      require(f.channel_count >= 1 && f.channel_count <= gy::kMaxChannels);
      require(f.gyro_present == ((f.flags & gy::kFlagGyro) != 0));
      require(lost < 32768);
      run.frames.push_back(f);
    });
    require(dec.buffered() < gy::kMaxFrameBytes);
  }
  dec.finish();
  require(dec.buffered() == 0);
  run.stats = dec.stats();
  run.gaps = dec.counters().gaps;
  return run;
}

void fuzz_serial(std::span<const std::uint8_t> in, std::size_t chunk) {
  const SerialRun whole = decode(in, in.size() + 1);
  const SerialRun split = decode(in, chunk);
  // How the bytes arrive must not change what is decoded.
  require(whole.frames.size() == split.frames.size());
  for (std::size_t i = 0; i < whole.frames.size(); ++i) require(whole.frames[i] == split.frames[i]);
  require(whole.stats.discarded_bytes == split.stats.discarded_bytes);
  require(whole.stats.bad_frames == split.stats.bad_frames);
  require(whole.gaps == split.gaps);
  // Every byte is in a good frame or counted as discarded; the bad-frame reasons add up.
  std::size_t in_frames = 0;
  for (const gy::Frame& f : whole.frames) {
    in_frames += gy::serial_frame_size(f.channel_count, f.gyro_present);
    // The encoder gives back a frame that decodes to the same values.
    const std::vector<std::uint8_t> again = gy::encode_serial(f);
    const SerialRun back = decode(again, again.size());
    require(back.frames.size() == 1 && back.frames[0] == f && back.stats.discarded_bytes == 0);
  }
  require(in_frames + whole.stats.discarded_bytes == in.size());
  const gy::SerialStats& s = whole.stats;
  require(s.bad_frames == s.bad_crc + s.bad_version + s.bad_count + s.truncated);
  require(s.frames == whole.frames.size());
}

void fuzz_can(std::span<const std::uint8_t> in, int channels) {
  gy::CanReassembler reasm(gy::CanConfig{gy::kDefaultCanBaseId, channels});
  std::uint64_t our_bytes = 0, delivered = 0;
  for (std::size_t i = 0; i + 2 <= in.size(); i += 10) {
    gy::CanRecord rec;
    rec.id = gy::kDefaultCanBaseId + (in[i] % 16) - 1;  // 0x2FF (foreign) .. 0x30E
    rec.extended = (in[i] & 0x80) != 0;
    rec.dlc = static_cast<std::uint8_t>(in[i + 1] % 9);
    for (std::size_t j = 0; j < 8 && i + 2 + j < in.size(); ++j) rec.data[j] = in[i + 2 + j];
    if (!rec.extended && rec.id >= gy::kDefaultCanBaseId && rec.id <= gy::kDefaultCanBaseId + gy::kMaxCanGroups) {
      our_bytes += rec.dlc;
    }
    gy::Frame f;
    const auto step = reasm.feed(rec, f);
    if (step.frame) {
      ++delivered;
      require(f.channel_count == reasm.config().channels);
      require(!f.gyro_present);
      require(step.lost_before < 32768);
    }
  }
  reasm.finish();
  const gy::CanStats& s = reasm.stats();
  require(s.frames == delivered);
  require(s.discarded_bytes <= our_bytes);
  require(s.missing_groups <= s.bad_frames * static_cast<std::uint64_t>(gy::can_group_count(channels)));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2) return 0;
  const std::span<const std::uint8_t> rest(data + 2, size - 2);
  if (data[0] & 1) {
    fuzz_can(rest, 1 + data[1] % gy::kMaxChannels);
  } else {
    fuzz_serial(rest, 1 + data[1] % 64);
  }
  return 0;
}
