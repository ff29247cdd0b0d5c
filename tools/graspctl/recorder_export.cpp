// graspctl clip export --csv | --bvh | --xdf: the fused frames of a clip as CSV rows or a BVH skeleton, or the
// clip's frames, device samples and events as an XDF file; graspctl session export --xdf: a session's clips as
// one XDF file (docs/xdf-export.md).
#include <filesystem>
#include <fstream>
#include <iostream>

#include <fmt/format.h>

#include "recorder/clip_export.hpp"
#include "recorder/clip_reader.hpp"
#include "recorder/clip_xdf.hpp"
#include "recorder/file_sink.hpp"
#include "recorder/session_manifest.hpp"
#include "recorder/xdf_writer.hpp"
#include "tools/graspctl/recorder_commands.hpp"

namespace graspd::tools::recorder_cli {
namespace rec = graspd::recorder;

int export_xdf(const std::vector<std::string>& files, const std::string& output, const char* command) {
  std::vector<std::vector<std::uint8_t>> data;
  std::vector<rec::NamedClip> clips;
  data.reserve(files.size());
  for (const std::string& file : files) {
    auto bytes = rec::read_whole_file(file);
    if (!bytes) {
      std::cerr << "graspctl " << command << ": " << bytes.error().message << "\n";
      return 1;
    }
    data.push_back(std::move(*bytes));
    clips.push_back({file, data.back()});
  }
  auto xdf = rec::clips_to_xdf(clips);
  if (!xdf) {
    std::cerr << "graspctl " << command << ": " << xdf.error().message << "\n";
    return 1;
  }
  for (const std::string& w : xdf->warnings) std::cerr << "graspctl " << command << ": " << w << "\n";
  if (auto st = rec::xdf::write_file(output, xdf->file); !st) {
    std::cerr << "graspctl " << command << ": writing " << output << ": " << st.error().message << "\n";
    return 1;
  }
  return xdf->damaged ? 1 : 0;  // written, but without the bad chunks' frames and bytes (said on stderr)
}

int session_export(const std::string& dir, const std::string& output) {
  auto manifest = rec::load_manifest(dir);
  if (!manifest) {
    std::cerr << "graspctl session export: " << manifest.error().message << "\n";
    return 1;
  }
  std::vector<std::string> files;
  for (const rec::ManifestTrial& t : manifest->trials) {
    if (t.clip.empty() || t.status == "pending" || t.status == "recording") continue;  // nothing final to read
    files.push_back((std::filesystem::path(dir) / t.clip).string());
  }
  if (files.empty()) {
    std::cerr << "graspctl session export: " << dir << "/session.json lists no recorded clip\n";
    return 1;
  }
  return export_xdf(files, output, "session export");
}

int clip_export(const ExportArgs& args) {
  if (args.xdf) return export_xdf({args.file}, args.output, "clip export");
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
