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
  auto loaded = load_clip_frames(args.file, "clip export");
  if (!loaded) return 1;
  const std::vector<v1::ClipFrame>& frames = loaded->frames;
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
  return loaded->scan.first_bad ? 1 : 0;  // written, but without the frames of the bad chunks (said on stderr)
}

}  // namespace graspd::tools::recorder_cli
