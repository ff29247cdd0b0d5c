// Channel sources for the Gypsy emulator: the built-in arm reach and JSON-lines files.
#include "drivers/gypsy/channel_source.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>

#include <nlohmann/json.hpp>

namespace graspd::drivers::gypsy {

std::uint16_t raw_from_deg(double angle_deg, double offset, double gain_deg) {
  const double raw = std::round(offset + angle_deg / gain_deg);
  return static_cast<std::uint16_t>(std::clamp(raw, 0.0, static_cast<double>(kMaxChannelValue)));
}

namespace {

// 0 → 1 → 0 over one cycle, smooth at both ends (raised cosine).
double reach_phase(core::Nanos t_ns, core::Nanos cycle_ns) {
  const double u = static_cast<double>(t_ns % cycle_ns) / static_cast<double>(cycle_ns);
  return 0.5 - 0.5 * std::cos(2.0 * std::numbers::pi * u);
}

}  // namespace

std::array<double, 7> ArmMotionSource::angles_deg(core::Nanos t_ns) const {
  const double p = reach_phase(t_ns, cycle_ns_);
  // From hanging straight down to reaching forward at table height, hand turned to grasp.
  return {70.0 * p, 15.0 * p, -10.0 * p, 60.0 * p, 45.0 * p, 10.0 * p, -5.0 * p};
}

bool ArmMotionSource::next(std::int64_t /*index*/, core::Nanos t_ns, SourceFrame& out) {
  const std::array<double, 7> a = angles_deg(t_ns);
  std::fill(out.channels.begin(), out.channels.end(), raw_from_deg(0.0));
  for (std::size_t i = 0; i < a.size(); ++i) out.channels[i] = raw_from_deg(a[i]);
  out.contacts = kFlagLeftHeel | kFlagLeftBall | kFlagRightHeel | kFlagRightBall;
  // d/dt of 70·(0.5 − 0.5 cos 2πt/T) = 70·π/T·sin(2πt/T) °/s
  const double cycle_s = static_cast<double>(cycle_ns_) / 1e9;
  const double u = static_cast<double>(t_ns % cycle_ns_) / static_cast<double>(cycle_ns_);
  const double rate_dps = 70.0 * std::numbers::pi / cycle_s * std::sin(2.0 * std::numbers::pi * u);
  out.gyro_centi_dps = std::array<std::int16_t, 3>{static_cast<std::int16_t>(std::lround(rate_dps * 100.0)), 0, 0};
  return true;
}

core::Result<SourceFrame> parse_channel_line(const std::string& line, int channels, const std::string& where) {
  nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
  if (j.is_discarded()) return core::make_error(where + ": not JSON");
  SourceFrame f;
  const nlohmann::json* values = &j;
  if (j.is_object()) {
    if (!j.contains("channels")) return core::make_error(where + ": object without \"channels\"");
    values = &j["channels"];
    if (j.contains("contacts")) {
      if (!j["contacts"].is_number_integer() || j["contacts"].get<int>() < 0 || j["contacts"].get<int>() > 15) {
        return core::make_error(where + ": \"contacts\" must be an integer 0..15");
      }
      f.contacts = static_cast<std::uint8_t>(j["contacts"].get<int>());
    }
    if (j.contains("gyro")) {
      const auto& g = j["gyro"];
      if (!g.is_array() || g.size() != 3) return core::make_error(where + ": \"gyro\" must be 3 integers");
      std::array<std::int16_t, 3> v{};
      for (std::size_t i = 0; i < 3; ++i) {
        if (!g[i].is_number_integer() || g[i].get<long>() < -32768 || g[i].get<long>() > 32767) {
          return core::make_error(where + ": gyro[" + std::to_string(i) + "] must be an int16");
        }
        v[i] = static_cast<std::int16_t>(g[i].get<long>());
      }
      f.gyro_centi_dps = v;
    }
  }
  if (!values->is_array()) return core::make_error(where + ": expected an array of channel values");
  if (static_cast<int>(values->size()) != channels) {
    return core::make_error(where + ": " + std::to_string(values->size()) + " values, expected " +
                            std::to_string(channels) + " (--channels)");
  }
  for (int i = 0; i < channels; ++i) {
    const auto& v = (*values)[static_cast<std::size_t>(i)];
    if (!v.is_number_integer() || v.get<long>() < 0 || v.get<long>() > kMaxChannelValue) {
      return core::make_error(where + ": channel " + std::to_string(i) + " must be an integer 0..4095");
    }
    f.channels[static_cast<std::size_t>(i)] = static_cast<std::uint16_t>(v.get<long>());
  }
  return f;
}

core::Result<std::unique_ptr<JsonLinesSource>> JsonLinesSource::load(const std::string& path, int channels,
                                                                     bool loop) {
  std::ifstream in(path);
  if (!in) return core::make_error(path + ": cannot open motion file");
  std::vector<SourceFrame> frames;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    auto f = parse_channel_line(line, channels, path + ":" + std::to_string(n));
    if (!f) return f.error();
    frames.push_back(f.value());
  }
  if (frames.empty()) return core::make_error(path + ": motion file has no frames");
  return std::unique_ptr<JsonLinesSource>(new JsonLinesSource(std::move(frames), loop));
}

bool JsonLinesSource::next(std::int64_t index, core::Nanos /*t_ns*/, SourceFrame& out) {
  const auto n = static_cast<std::int64_t>(frames_.size());
  if (index >= n && !loop_) return false;
  out = frames_[static_cast<std::size_t>(index % n)];
  return true;
}

}  // namespace graspd::drivers::gypsy
