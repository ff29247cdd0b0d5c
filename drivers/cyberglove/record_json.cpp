// JSON lines for decoded CyberGlove records (nlohmann ordered_json keeps the documented key order).
#include "drivers/cyberglove/record_json.hpp"

#include <nlohmann/json.hpp>

namespace graspd::drivers::cyberglove {

std::string record_json(const Record& r, std::span<const double> angles_rad) {
  nlohmann::ordered_json j;
  j["kind"] = std::string(1, r.kind);
  j["raw"] = std::vector<std::uint16_t>(r.values().begin(), r.values().end());
  j["ticks"] = r.ticks ? nlohmann::ordered_json(*r.ticks) : nlohmann::ordered_json(nullptr);
  if (r.status) {
    j["status"] = {{"plugged", r.status->plugged}, {"switch", r.status->wrist_switch}, {"light", r.status->light}};
  } else {
    j["status"] = nullptr;
  }
  j["error"] = r.error != 0 ? nlohmann::ordered_json(std::string("e") + r.error) : nlohmann::ordered_json(nullptr);
  if (r.timecode[0] != 0) j["timecode"] = std::string(r.timecode.begin(), r.timecode.end());
  if (!angles_rad.empty()) j["angles_rad"] = std::vector<double>(angles_rad.begin(), angles_rad.end());
  return j.dump();
}

std::string totals_json(const DecoderCounters& c) {
  nlohmann::ordered_json j;
  j["records"] = c.records;
  j["discarded_bytes"] = c.discarded_bytes;
  j["bad_records"] = c.bad_records;
  return j.dump();
}

Expectation expectation_for_command(std::span<const std::uint8_t> cmd) {
  if (cmd.empty() || cmd[0] == 'S') return {};
  if ((cmd[0] == '?' || cmd[0] == kHiresPrefix) && cmd.size() >= 2) {
    if (cmd[0] == kHiresPrefix && cmd[1] == 'S') return {kHiresPrefix, 'S'};
    return {cmd[0], cmd[1]};
  }
  return {cmd[0], 0};
}

}  // namespace graspd::drivers::cyberglove
