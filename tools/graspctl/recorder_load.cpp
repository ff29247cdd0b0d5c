// Reading a clip's fused frames for `graspctl clip export` and `clip plot`.
#include <iostream>

#include <fmt/format.h>

#include "recorder/file_sink.hpp"
#include "tools/graspctl/recorder_commands.hpp"

namespace graspd::tools::recorder_cli {
namespace rec = graspd::recorder;

std::optional<ClipFrames> load_clip_frames(const std::string& file, const char* command) {
  auto data = rec::read_whole_file(file);
  if (!data) {
    std::cerr << "graspctl " << command << ": " << data.error().message << "\n";
    return std::nullopt;
  }
  ClipFrames out;
  rec::ScanVisitors visit;
  visit.on_frame = [&](const v1::ClipFrame& f, std::uint64_t) { out.frames.push_back(f); };
  out.scan = rec::scan_clip(*data, visit);
  if (!out.scan.header) {
    std::cerr << fmt::format("graspctl {}: {}: not a readable clip: {}\n", command, file, rec::damage_text(out.scan));
    return std::nullopt;
  }
  if (out.scan.first_bad) {
    std::cerr << fmt::format("graspctl {}: {}: damaged: {}; the frames of the bad chunks are missing\n", command, file,
                             rec::damage_text(out.scan));
  }
  return out;
}

}  // namespace graspd::tools::recorder_cli
