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
  auto loaded = load_clip_frames(args.file, "clip plot");
  if (!loaded) return 1;
  const rec::ClipScan& scan = loaded->scan;
  const std::vector<v1::ClipFrame>& frames = loaded->frames;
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
