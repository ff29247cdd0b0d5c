// Emulator motion files: JSON lines, one array of raw sensor values (wire order) per line.
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "drivers/cyberglove/emulator.hpp"

namespace graspd::drivers::cyberglove {

core::Result<std::vector<std::vector<std::uint16_t>>> load_motion_file(const std::string& path, int sensors) {
  std::ifstream in(path);
  if (!in) return core::make_error(path + ": cannot open motion file");
  std::vector<std::vector<std::uint16_t>> frames;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const auto j = nlohmann::json::parse(line, nullptr, false);
    const std::string where = path + ":" + std::to_string(line_no) + ": ";
    if (!j.is_array()) return core::make_error(where + "expected a JSON array of raw sensor values");
    if (static_cast<int>(j.size()) < sensors) {
      return core::make_error(where + "expected " + std::to_string(sensors) + " values, got " +
                              std::to_string(j.size()));
    }
    std::vector<std::uint16_t> row;
    for (const auto& v : j) {
      if (!v.is_number_integer() || v.get<long>() < 1 || v.get<long>() > 4094) {
        return core::make_error(where + "values must be integers 1..4094 (a raw 0 cannot be sent)");
      }
      row.push_back(static_cast<std::uint16_t>(v.get<long>()));
    }
    frames.push_back(std::move(row));
  }
  if (frames.empty()) return core::make_error(path + ": motion file has no frames");
  return frames;
}

}  // namespace graspd::drivers::cyberglove
