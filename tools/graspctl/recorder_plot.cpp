// graspctl clip plot: the SVG of recorder/clip_plot.hpp for one clip.
#include <fstream>
#include <iostream>

#include <fmt/format.h>

#include "recorder/clip_plot.hpp"
#include "recorder/clip_reader.hpp"
#include "recorder/file_sink.hpp"
#include "tools/graspctl/recorder_commands.hpp"

namespace graspd::tools::recorder_cli {
namespace rec = graspd::recorder;

int clip_plot(const PlotArgs& args) {
  auto data = rec::read_whole_file(args.file);
  if (!data) {
    std::cerr << "graspctl clip plot: " << data.error().message << "\n";
    return 1;
  }
  std::vector<v1::ClipFrame> frames;
  rec::ScanVisitors visit;
  visit.on_frame = [&](const v1::ClipFrame& f, std::uint64_t) { frames.push_back(f); };
  const rec::ClipScan scan = rec::scan_clip(*data, visit);
  if (!scan.header) {
    std::cerr << fmt::format("graspctl clip plot: {}: not a readable clip\n", args.file);
    return 1;
  }
  if (scan.first_bad) {
    std::cerr << fmt::format("graspctl clip plot: {}: warning: stopped at the bad chunk at offset {} ({})\n",
                             args.file, scan.first_bad->offset, scan.first_bad->reason);
  }
  const std::string title = fmt::format("{}  angle {:g}°  attempt {}  ({} frames, {})", scan.header->trial_id(),
                                        scan.header->angle_deg(), scan.header->attempt(), frames.size(),
                                        rec::clip_state(scan));
  const std::string svg = rec::plot_svg(frames, scan.events, args.tag_interval, title);
  if (args.output == "-") {
    std::cout << svg;
    return 0;
  }
  std::ofstream out(args.output, std::ios::binary | std::ios::trunc);
  out << svg;
  if (!out) {
    std::cerr << "graspctl clip plot: writing " << args.output << " failed\n";
    return 1;
  }
  return 0;
}

}  // namespace graspd::tools::recorder_cli
