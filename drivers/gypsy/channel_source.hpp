// What drives the Gypsy emulator's channel values: a small interface (ChannelSource) so the simulated subject
// (drivers/sim) can plug in later, a built-in smooth right-arm motion, and a JSON-lines file of channel arrays.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/result.hpp"
#include "core/time.hpp"
#include "drivers/gypsy/codec.hpp"

namespace graspd::drivers::gypsy {

// One frame's worth of device state.
struct SourceFrame {
  std::array<std::uint16_t, kMaxChannels> channels{};  // 12-bit raw counts; the first `channels` are sent
  std::uint8_t contacts = 0;                           // foot-contact flag bits (bit0..bit3)
  std::optional<std::array<std::int16_t, 3>> gyro_centi_dps;  // sent only when the emulator has --gyro
};

class ChannelSource {
 public:
  virtual ~ChannelSource() = default;
  // Fills `out` for frame number `index` at `t_ns` since the stream started (index × period). Returns false
  // when the source has no more frames (the emulator then stops).
  virtual bool next(std::int64_t index, core::Nanos t_ns, SourceFrame& out) = 0;
};

// Raw count for an angle with the subject file's default calibration (offset 2048, 0.088 °/count), clamped to
// 0..4095.
std::uint16_t raw_from_deg(double angle_deg, double offset = 2048.0, double gain_deg = 0.088);

// A repeating reach for the default right-arm channel map (docs/device-gypsy.md): channels 0..6 = shoulder
// flexion, abduction, rotation, elbow flexion, forearm pronation, wrist flexion, wrist deviation; a smooth
// (raised-cosine) reach out and back over `cycle_ns`; every other channel stays at the null pose (2048). Both
// feet on the ground (contacts 0x0F). Gyro: the shoulder-flexion rate on x, 0 on y and z.
class ArmMotionSource final : public ChannelSource {
 public:
  explicit ArmMotionSource(core::Nanos cycle_ns = 4 * core::kNsPerSec) : cycle_ns_(cycle_ns) {}
  bool next(std::int64_t index, core::Nanos t_ns, SourceFrame& out) override;
  // The joint angles (degrees, channels 0..6) at t_ns; what next() encodes.
  std::array<double, 7> angles_deg(core::Nanos t_ns) const;

 private:
  core::Nanos cycle_ns_;
};

// Frames from a JSON-lines file: each non-blank line is an array of `channels` integers 0..4095, or an object
// {"channels":[...], "contacts":N, "gyro":[x,y,z]} (contacts and gyro optional). Plays the lines in order, then
// ends (or starts over when `loop`).
class JsonLinesSource final : public ChannelSource {
 public:
  // Errors name the path, the line and what is wrong (wrong count, value out of range, not JSON).
  static core::Result<std::unique_ptr<JsonLinesSource>> load(const std::string& path, int channels, bool loop);
  bool next(std::int64_t index, core::Nanos t_ns, SourceFrame& out) override;
  std::size_t size() const { return frames_.size(); }

 private:
  JsonLinesSource(std::vector<SourceFrame> frames, bool loop) : frames_(std::move(frames)), loop_(loop) {}
  std::vector<SourceFrame> frames_;
  bool loop_ = false;
};

// Parses one line of such a file (exposed for tests). `where` prefixes error messages ("motion.jsonl:3").
core::Result<SourceFrame> parse_channel_line(const std::string& line, int channels, const std::string& where);

}  // namespace graspd::drivers::gypsy
