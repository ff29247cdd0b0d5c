// Gypsy exoskeleton raw frame v1 (docs/device-gypsy.md): serial frame encoder/decoder and CAN frame-set
// encoder/reassembler. Pure: no I/O, no clock, no allocation in the steady state.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace graspd::drivers::gypsy {

inline constexpr std::uint8_t kSync0 = 0x47;  // 'G'
inline constexpr std::uint8_t kSync1 = 0x59;  // 'Y'
inline constexpr std::uint8_t kFormatVersion = 1;
inline constexpr int kMaxChannels = 48;
inline constexpr std::uint16_t kMaxChannelValue = 4095;  // 12-bit ADC words
inline constexpr std::size_t kHeaderBytes = 7;           // sync(2) version(1) count(1) counter(2) flags(1)
inline constexpr std::size_t kGyroBytes = 6;
inline constexpr std::size_t kCrcBytes = 2;
inline constexpr std::size_t kMaxFrameBytes = kHeaderBytes + 2 * kMaxChannels + kGyroBytes + kCrcBytes;  // 111

// Flag bits (byte 6).
inline constexpr std::uint8_t kFlagLeftHeel = 0x01;
inline constexpr std::uint8_t kFlagLeftBall = 0x02;
inline constexpr std::uint8_t kFlagRightHeel = 0x04;
inline constexpr std::uint8_t kFlagRightBall = 0x08;
inline constexpr std::uint8_t kFlagGyro = 0x10;

// One exoskeleton frame as on the wire.
struct Frame {
  std::uint16_t counter = 0;     // wraps at 65536
  std::uint8_t flags = 0;        // raw flag byte (foot contacts, bit4 = gyro block present on serial)
  std::uint8_t channel_count = 0;
  std::array<std::uint16_t, kMaxChannels> channels{};  // first channel_count are valid; 0..4095 on a good suit
  bool gyro_present = false;     // serial: flag bit4; CAN: never (the CAN frame set has no gyro block)
  std::array<std::int16_t, 3> gyro_centi_dps{};         // x, y, z in 0.01 °/s

  std::span<const std::uint16_t> values() const { return {channels.data(), channel_count}; }
};

bool operator==(const Frame& a, const Frame& b);

// CRC-16/CCITT-FALSE: poly 0x1021, init 0xFFFF, no reflection, no xor-out.
std::uint16_t crc16_ccitt_false(std::span<const std::uint8_t> bytes);

// Bytes of a serial frame with `channels` channels (1..48) and with or without the gyro block.
std::size_t serial_frame_size(int channels, bool gyro);

// Encodes a serial frame into `out` (at least serial_frame_size bytes); returns the size written, or 0 when the
// frame cannot be encoded (channel_count outside 1..48). gyro_present sets flag bit4; values are written as
// given (values > 4095 are encodable so tests can make them).
std::size_t encode_serial(const Frame& frame, std::span<std::uint8_t> out);
std::vector<std::uint8_t> encode_serial(const Frame& frame);

// Counts jumps in the frame counter. Consecutive counters (65535 → 0 included) are not gaps.
struct CounterTracker {
  std::optional<std::uint16_t> last;
  std::uint64_t gaps = 0;         // discontinuities of any kind
  std::uint64_t lost_frames = 0;  // sum of forward jump sizes − 1

  // Returns the number of frames missing before `counter` (0 when consecutive or first). A backward jump or a
  // repeated counter (delta 0 or ≥ 32768) is counted as a gap with no lost frames and returns 0.
  std::uint32_t observe(std::uint16_t counter);
  // Frames between last and counter, modulo 65536 (1 when consecutive).
  static std::uint32_t delta(std::uint16_t from, std::uint16_t to) {
    return static_cast<std::uint16_t>(to - from);
  }
};

struct SerialStats {
  std::uint64_t frames = 0;           // good frames delivered
  std::uint64_t discarded_bytes = 0;  // bytes that were not part of a good frame
  std::uint64_t bad_frames = 0;       // sync word found but the frame was rejected (sum of the four below)
  std::uint64_t bad_crc = 0;
  std::uint64_t bad_version = 0;
  std::uint64_t bad_count = 0;        // channel count 0 or > 48
  std::uint64_t truncated = 0;        // a frame cut off by the end of the stream (finish())
  std::uint64_t resyncs = 0;          // times the decoder lost sync and had to hunt (garbage runs + bad frames)
};

// Incremental serial decoder (a gpsd-style lexer): hunts for "GY", waits for a whole frame, checks version,
// count and CRC. On a rejected frame it drops only the first sync byte and hunts again from the byte after it,
// so a real frame that began inside the rejected one is found.
class SerialDecoder {
 public:
  struct Step {
    std::size_t consumed = 0;  // input bytes taken
    bool frame = false;        // `out` holds a new frame
    std::uint32_t lost_before = 0;  // counter gap before this frame (CounterTracker::observe)
  };

  // Takes bytes from `in` until one frame is complete or `in` is used up. Call again with the rest.
  Step step(std::span<const std::uint8_t> in, Frame& out);

  // Calls on_frame(const Frame&, std::uint32_t lost_before) for every frame in `in`.
  template <class OnFrame>
  void feed(std::span<const std::uint8_t> in, OnFrame&& on_frame) {
    Frame f;
    while (true) {
      const Step s = step(in, f);
      in = in.subspan(s.consumed);
      if (s.frame) on_frame(static_cast<const Frame&>(f), s.lost_before);
      if (!s.frame && in.empty()) break;
    }
  }

  // End of stream: bytes still buffered are discarded (a buffered frame start counts as truncated / bad).
  void finish();
  // Forgets buffered bytes without counting them (a new connection); the counter tracker is kept so a gap across
  // a reconnect is still seen.
  void reset_stream() { len_ = 0; head_ = 0; hunting_ = false; }

  const SerialStats& stats() const { return stats_; }
  const CounterTracker& counters() const { return tracker_; }
  std::size_t buffered() const { return len_ - head_; }

 private:
  enum class Parse { need_more, dropped, frame };
  Parse parse_one(Frame& out);
  void drop(std::size_t n);
  void compact();

  std::array<std::uint8_t, 2 * kMaxFrameBytes> buf_{};
  std::size_t head_ = 0;  // first unparsed byte
  std::size_t len_ = 0;   // end of valid bytes
  bool hunting_ = false;  // inside a run of discarded bytes (one resync per run)
  SerialStats stats_;
  CounterTracker tracker_;
};

// ---------------------------------------------------------------- CAN frame set

inline constexpr std::uint32_t kDefaultCanBaseId = 0x300;
inline constexpr int kMaxCanGroups = 12;  // 48 channels / 4

// A classic CAN data frame as the codec sees it (the driver copies transport::CanFrame into this; the codec does
// not include the transport).
struct CanRecord {
  std::uint32_t id = 0;
  bool extended = false;
  std::uint8_t dlc = 0;
  std::array<std::uint8_t, 8> data{};
};

struct CanConfig {
  std::uint32_t base_id = kDefaultCanBaseId;  // sync at base, group k at base + 1 + k (11-bit ids)
  int channels = 18;                          // channels per frame, 1..48 (fixes the number of groups)
};

inline int can_group_count(int channels) { return (channels + 3) / 4; }

// The frames of one exoskeleton frame on CAN: the sync (DLC 3) then groups 0..G-1 (DLC 8, unused channel slots of
// the last group zero). Returns the number written to `out` (1 + G), 0 when channel_count is outside 1..48.
std::size_t encode_can(const Frame& frame, std::uint32_t base_id, std::span<CanRecord> out);
std::vector<CanRecord> encode_can(const Frame& frame, std::uint32_t base_id);

struct CanStats {
  std::uint64_t frames = 0;            // complete frames delivered
  std::uint64_t bad_frames = 0;        // frames dropped: incomplete at the next sync / end, conflicting duplicate
  std::uint64_t missing_groups = 0;    // groups absent from the dropped incomplete frames
  std::uint64_t duplicate_groups = 0;  // a group seen twice in one frame (identical: ignored; different: drop)
  std::uint64_t orphan_groups = 0;     // a group with no sync before it (or after its frame was complete)
  std::uint64_t malformed = 0;         // our id with a DLC too short for its content
  std::uint64_t foreign = 0;           // frames not in our id range (ignored, not an error)
  std::uint64_t discarded_bytes = 0;   // data bytes of our frames that did not end up in a complete frame
};

// Reassembles frames from the CAN frame set. A frame is delivered as soon as all its groups have arrived (in
// any order); a sync while a frame is still incomplete drops that frame (counted, never delivered).
class CanReassembler {
 public:
  struct Step {
    bool frame = false;
    std::uint32_t lost_before = 0;
  };

  explicit CanReassembler(CanConfig config = {});
  // Feeds one CAN frame; when it completes a frame, `out` holds it.
  Step feed(const CanRecord& rec, Frame& out);
  // End of stream: an incomplete pending frame is dropped and counted.
  void finish();
  // New connection: the pending frame is forgotten without counting; counters are kept.
  void reset_stream() { pending_ = false; }

  const CanConfig& config() const { return config_; }
  const CanStats& stats() const { return stats_; }
  const CounterTracker& counters() const { return tracker_; }

 private:
  void drop_pending();
  Step on_sync(const CanRecord& rec);
  Step on_group(int k, const CanRecord& rec, Frame& out);

  CanConfig config_;
  int groups_ = 0;
  bool pending_ = false;
  Frame work_{};
  std::uint16_t have_mask_ = 0;           // groups received for the pending frame
  std::uint64_t pending_bytes_ = 0;       // data bytes held by the pending frame
  CanStats stats_;
  CounterTracker tracker_;
};

}  // namespace graspd::drivers::gypsy
