// A subject's calibration file (TOML, docs/subject-file.md): segment lengths, exoskeleton map and trims,
// glove gains and the flat-hand / fist poses. Loaded and validated once at start-up; every error names the key.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/geometry.hpp"
#include "core/result.hpp"

namespace graspd::core {

enum class Hand { right, left };

std::string_view to_string(Hand hand);

inline constexpr std::size_t kMaxExoChannels = 48;  // docs/device-gypsy.md: 1..48 raw channels
inline constexpr std::size_t kMaxGloveSensors = 22; // docs/device-cyberglove.md: 18 or 22 sensors

// [arm]: lab frame, Z up, metres.
struct ArmGeometry {
  Vec3 shoulder_m;            // shoulder joint centre
  double upper_arm_m = 0.30;  // shoulder → elbow
  double forearm_m = 0.25;    // elbow → wrist
  double hand_m = 0.19;       // wrist → middle fingertip (scales the hand model)
};

// The seven arm joint axes, in the order of the default channel map (docs/device-gypsy.md).
enum class ArmAxis : std::size_t {
  shoulder_flexion = 0,
  shoulder_abduction,
  shoulder_rotation,
  elbow_flexion,
  forearm_pronation,
  wrist_flexion,
  wrist_deviation,
};
inline constexpr std::size_t kArmAxes = 7;
// TOML key of each axis in [exo], indexed by ArmAxis.
inline constexpr std::array<std::string_view, kArmAxes> kArmAxisKeys = {
    "shoulder_flexion", "shoulder_abduction", "shoulder_rotation", "elbow_flexion",
    "forearm_pronation", "wrist_flexion", "wrist_deviation"};

// [exo]: which raw channel carries each axis, and per-channel null-pose offset (counts) and gain (deg/count).
struct ExoCalibration {
  std::array<std::size_t, kArmAxes> channel = {0, 1, 2, 3, 4, 5, 6};  // indexed by ArmAxis
  std::vector<double> offset;    // raw counts in the null pose, one per channel
  std::vector<double> gain_deg;  // degrees per count, one per channel (same length as offset)

  std::size_t channels() const { return offset.size(); }
  std::size_t channel_of(ArmAxis axis) const { return channel[static_cast<std::size_t>(axis)]; }
};

// [glove]: per-sensor calibration in wire order (docs/device-cyberglove.md "Sensor order").
struct GloveCalibration {
  std::size_t sensors = 22;      // 18 or 22
  std::vector<double> offset;    // raw value at 0 rad
  std::vector<double> gain_rad;  // radians per raw count
  std::vector<double> flat_raw;  // raw values in the flat-hand pose (cf = 1)
  std::vector<double> fist_raw;  // raw values in the fist pose (cf = 0)
};

struct Subject {
  std::string id;              // [subject] id
  Hand hand = Hand::right;     // [subject] hand
  ArmGeometry arm;             // [arm]
  ExoCalibration exo;          // [exo]
  GloveCalibration glove;      // [glove]
};

// Reads and validates a subject file. Errors read "<path>: <key>: <what>" (e.g. "S01.toml: glove.offset: expected
// 22 values (glove.sensors), got 18").
Result<Subject> load_subject(const std::string& path);
// The same from text; `name` stands for the file in error messages.
Result<Subject> parse_subject(std::string_view text, std::string_view name);
// TOML text that parse_subject reads back to an equal Subject (doubles printed round-trip exact).
std::string format_subject(const Subject& subject);
// Checks ranges and lengths of a Subject built in code (parse_subject runs it too). Errors name the key.
Status validate_subject(const Subject& subject);

// Joint angle (rad) = gain × (raw − offset), per glove sensor. `sensor` < glove.sensors.
inline double glove_angle_rad(const GloveCalibration& glove, std::size_t sensor, double raw) {
  return glove.gain_rad[sensor] * (raw - glove.offset[sensor]);
}
// All sensors: out[i] = glove_angle_rad(glove, i, raw[i]) for i < min(raw.size(), out.size(), glove.sensors).
void glove_angles_rad(const GloveCalibration& glove, std::span<const double> raw, std::span<double> out);
void glove_angles_rad(const GloveCalibration& glove, std::span<const std::uint16_t> raw, std::span<double> out);

// Exoskeleton angle (deg) = gain × (raw − offset) for the channel that carries `axis`; raw.size() must exceed it.
inline double exo_angle_deg(const ExoCalibration& exo, ArmAxis axis, std::span<const std::uint16_t> raw) {
  const std::size_t c = exo.channel_of(axis);
  return exo.gain_deg[c] * (static_cast<double>(raw[c]) - exo.offset[c]);
}

}  // namespace graspd::core
