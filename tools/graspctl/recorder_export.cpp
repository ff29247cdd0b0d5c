// graspctl clip export --csv | --bvh | --xdf: the fused frames of a clip as CSV rows or a BVH skeleton, or the
// clip's frames, device samples and events as an XDF file; graspctl session export --xdf: a session's clips as
// one XDF file (docs/xdf-export.md).
#include <filesystem>
#include <fstream>
#include <iostream>

#include <fmt/format.h>

#include "matcher/live_matcher.hpp"
#include "matcher/tag.hpp"
#include "recorder/clip_export.hpp"
#include "recorder/clip_frame.hpp"
#include "recorder/clip_object.hpp"
#include "recorder/clip_reader.hpp"
#include "recorder/clip_xdf.hpp"
#include "recorder/file_sink.hpp"
#include "recorder/session_manifest.hpp"
#include "recorder/xdf_writer.hpp"
#include "tools/graspctl/recorder_commands.hpp"

namespace graspd::tools::recorder_cli {
namespace rec = graspd::recorder;
namespace xdf = graspd::recorder::xdf;

namespace {

// The live matcher's answer for every non-stale frame, as graspd would have served it with `tree` loaded and the
// clip header's object set (the query of capture/pipeline.hpp: the velocity from the frame before, zero after a
// stale frame or at a clip's first frame). Two streams: zone (0 far, 1 near, 2 inside), cf, distance, fallback;
// and the chosen "<clip> <frame>".
core::Status add_predictions(rec::ClipXdf& x, const std::vector<rec::NamedClip>& clips, const std::string& tree_path) {
  auto tree = matcher::MoveTree::load(tree_path, matcher::Verify::full);
  if (!tree) return core::make_error(tree_path + ": " + tree.error().message);
  if (tree->empty()) return core::make_error(tree_path + ": the tree has no tags");
  matcher::LiveMatcher live(std::make_shared<const matcher::MoveTree>(std::move(*tree)));
  xdf::Stream values, chosen;
  values.id = rec::kXdfPredictions;
  values.name = "graspd predictions";
  values.type = "Predictions";
  values.source_id = "graspd-matcher";
  values.channels = {{"zone", "", "Zone"}, {"cf", "", "ConvergenceFactor"}, {"distance", "", "ArmDistance"},
                     {"fallback", "", "Flag"}};
  chosen.id = rec::kXdfPredictedTags;
  chosen.name = "graspd predicted tags";
  chosen.type = "Markers";
  chosen.source_id = "graspd-matcher";
  chosen.format = xdf::Format::string;
  chosen.channels = {{"tag", "", "Marker"}};
  for (const rec::NamedClip& clip : clips) {
    std::vector<v1::ClipFrame> frames;
    rec::ScanVisitors visit;
    visit.on_frame = [&](const v1::ClipFrame& f, std::uint64_t) { frames.push_back(f); };
    const rec::ClipScan scan = rec::scan_clip(clip.bytes, visit);
    if (!scan.header) return core::make_error(clip.name + ": not a readable clip: " + rec::damage_text(scan));
    auto box = rec::clip_object(*scan.header, clip.name);
    if (!box) return box.error();
    live.reset();
    std::optional<matcher::ArmPositions> previous;
    for (const v1::ClipFrame& f : frames) {
      const fusion::FusedFrame ff = rec::from_clip_frame(f);
      const matcher::ArmPositions now{ff.shoulder, ff.elbow, ff.wrist};
      if (f.stale()) {
        previous.reset();
        continue;
      }
      matcher::LiveInput in;
      in.arm = matcher::arm_components_live(previous.value_or(now), now);
      in.effector_m = now.wrist_m;
      in.object = *box;
      in.time_ns = f.t_ns();
      previous = now;
      const matcher::Prediction p = live.update(in);
      if (!p.valid) {
        if (p.error.empty()) continue;
        return core::make_error(fmt::format("{}: frame at {} ns: {}", tree_path, f.t_ns(), p.error));
      }
      const double t = static_cast<double>(f.t_ns()) / 1e9;
      values.times_s.push_back(t);
      values.values.insert(values.values.end(),
                           {static_cast<double>(p.zone), p.cf, p.distance, p.fallback ? 1.0 : 0.0});
      chosen.times_s.push_back(t);
      chosen.strings.push_back(fmt::format("{} {}", p.clip, p.frame));
    }
  }
  x.file.streams.push_back(std::move(values));
  x.file.streams.push_back(std::move(chosen));
  return core::ok_status();
}

}  // namespace

int export_xdf(const std::vector<std::string>& files, const std::string& output, const char* command,
               const std::string& tree) {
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
  if (!tree.empty()) {
    if (auto st = add_predictions(*xdf, clips, tree); !st) {
      std::cerr << "graspctl " << command << ": " << st.error().message << "\n";
      return 1;
    }
  }
  if (auto st = rec::xdf::write_file(output, xdf->file); !st) {
    std::cerr << "graspctl " << command << ": writing " << output << ": " << st.error().message << "\n";
    return 1;
  }
  return xdf->damaged ? 1 : 0;  // written, but without the bad chunks' frames and bytes (said on stderr)
}

int session_export(const std::string& dir, const std::string& output, const std::string& tree) {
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
  return export_xdf(files, output, "session export", tree);
}

int clip_export(const ExportArgs& args) {
  if (args.xdf) return export_xdf({args.file}, args.output, "clip export", args.tree);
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
