// libFuzzer target for the subject file parser (core/subject.hpp). The input is the TOML text.
// Invariants (checked with __builtin_trap): an accepted subject validates, formats to TOML that parses back to an
// equal Subject, and formatting that again gives the same text; the calibration helpers stay in bounds.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/subject.hpp"

namespace core = graspd::core;

namespace {

void require(bool ok) {
  if (!ok) __builtin_trap();
}

bool same(const core::Subject& a, const core::Subject& b) {
  return a.id == b.id && a.hand == b.hand && a.arm.shoulder_m == b.arm.shoulder_m &&
         a.arm.upper_arm_m == b.arm.upper_arm_m && a.arm.forearm_m == b.arm.forearm_m &&
         a.arm.hand_m == b.arm.hand_m && a.exo.channel == b.exo.channel && a.exo.offset == b.exo.offset &&
         a.exo.gain_deg == b.exo.gain_deg && a.glove.sensors == b.glove.sensors &&
         a.glove.offset == b.glove.offset && a.glove.gain_rad == b.glove.gain_rad &&
         a.glove.flat_raw == b.glove.flat_raw && a.glove.fist_raw == b.glove.fist_raw;
}

void use_calibration(const core::Subject& s) {
  require(s.exo.gain_deg.size() == s.exo.channels() && s.exo.channels() <= core::kMaxExoChannels);
  for (std::size_t a = 0; a < core::kArmAxes; ++a) require(s.exo.channel[a] < s.exo.channels());
  require(s.glove.sensors <= core::kMaxGloveSensors && s.glove.offset.size() == s.glove.sensors &&
          s.glove.gain_rad.size() == s.glove.sensors);
  const std::vector<std::uint16_t> raw(core::kMaxExoChannels, 1000);
  for (std::size_t a = 0; a < core::kArmAxes; ++a) {
    (void)core::exo_angle_deg(s.exo, static_cast<core::ArmAxis>(a), raw);
  }
  std::array<double, core::kMaxGloveSensors> out{};
  core::glove_angles_rad(s.glove, std::span<const std::uint16_t>(raw.data(), core::kMaxGloveSensors), out);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto first = core::parse_subject(text, "fuzz.toml");
  if (!first) {
    require(first.error().message.rfind("fuzz.toml", 0) == 0);
    return 0;
  }
  require(static_cast<bool>(core::validate_subject(*first)));
  use_calibration(*first);
  const std::string text1 = core::format_subject(*first);
  const auto second = core::parse_subject(text1, "again.toml");
  require(second.ok());
  require(same(*first, *second));
  require(core::format_subject(*second) == text1);
  return 0;
}
