// graspctl clip export --csv | --bvh: the fused frames of a clip as CSV rows or a BVH skeleton.
#include <fstream>
#include <iostream>

#include <fmt/format.h>

#include "recorder/clip_reader.hpp"
#include "recorder/file_sink.hpp"
#include "recorder/clip_export.hpp"
#include "tools/graspctl/recorder_commands.hpp"

namespace graspd::tools::recorder_cli {
namespace rec = graspd::recorder;

int clip_export(const ExportArgs& args) {
  auto data = rec::read_whole_file(args.file);
  if (!data) {
    std::cerr << "graspctl clip export: " << data.error().message << "\n";
    return 1;
  }
  std::vector<v1::ClipFrame> frames;
  rec::ScanVisitors visit;
  visit.on_frame = [&](const v1::ClipFrame& f, std::uint64_t) { frames.push_back(f); };
  const rec::ClipScan scan = rec::scan_clip(*data, visit);
  if (!scan.header) {
    std::cerr << fmt::format("graspctl clip export: {}: not a readable clip ({})\n", args.file,
                             scan.first_bad ? scan.first_bad->reason : "no header");
    return 1;
  }
  if (scan.first_bad) {
    std::cerr << fmt::format("graspctl clip export: {}: warning: stopped at the bad chunk at offset {} ({}); "
                             "exporting the {} frames before it\n",
                             args.file, scan.first_bad->offset, scan.first_bad->reason, frames.size());
  }
  std::ofstream file;
  if (args.output != "-") {
    file.open(args.output, std::ios::binary | std::ios::trunc);
    if (!file) {
      std::cerr << "graspctl clip export: cannot create " << args.output << "\n";
      return 1;
    }
  }
  std::ostream& out = args.output == "-" ? std::cout : file;
  if (args.bvh) {
    rec::write_bvh(out, frames);
  } else {
    rec::write_csv(out, frames);
  }
  out.flush();
  if (!out) {
    std::cerr << "graspctl clip export: writing " << args.output << " failed\n";
    return 1;
  }
  return 0;
}

}  // namespace graspd::tools::recorder_cli
