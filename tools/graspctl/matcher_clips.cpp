// Reading a directory of recorder clips into the tagger's frames (the matcher itself depends on core only).
#include <algorithm>
#include <filesystem>
#include <fstream>

#include "matcher/tagger.hpp"
#include "recorder/clip_object.hpp"
#include "recorder/clip_reader.hpp"
#include "tools/graspctl/matcher_cli.hpp"

namespace graspd::tools {

namespace {

bool vec3_at(const google::protobuf::RepeatedField<double>& v, int i, core::Vec3& out) {
  if (v.size() < 3 * (i + 1)) return false;
  out = {v[3 * i], v[3 * i + 1], v[3 * i + 2]};
  return true;
}

// One clip's frames; a stale frame (no arm state) ends a run: tags need this frame and the next one whole.
// A clip with a bad chunk is left out (its text in *damaged): its frames would join across the damage.
core::Result<std::vector<matcher::Tag>> tags_of_clip(const TakeFile& file, std::uint32_t interval,
                                                     TakeIdentities& identities, std::vector<std::string>& damaged) {
  const std::filesystem::path& path = file.path;
  std::ifstream in(path, std::ios::binary);
  if (!in) return core::make_error(path.string() + ": cannot open for reading");
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::optional<matcher::ClipFrame>> frames;
  recorder::ScanVisitors visit;
  visit.on_frame = [&frames](const v1::ClipFrame& f, std::uint64_t) {
    matcher::ClipFrame c;
    c.t_ns = f.t_ns();
    bool ok = !f.stale() && vec3_at(f.shoulder(), 0, c.arm.shoulder_m) && vec3_at(f.elbow(), 0, c.arm.elbow_m) &&
              vec3_at(f.wrist(), 0, c.arm.wrist_m);
    c.cf = f.cf();
    c.hand.angles_rad.assign(f.hand_rad().begin(), f.hand_rad().end());
    std::array<core::Vec3, matcher::kKeypoints> k;
    bool kp = true;
    for (int i = 0; i < 5; ++i) kp = kp && vec3_at(f.fingertips(), i, k[i]);
    for (int i = 0; i < 3; ++i) kp = kp && vec3_at(f.palm(), i, k[5 + i]);
    if (kp) c.hand.keypoints_m = k;
    frames.push_back(ok ? std::optional<matcher::ClipFrame>(std::move(c)) : std::nullopt);
  };
  const recorder::ClipScan scan = recorder::scan_clip(bytes, visit);
  const auto usable = usable_take(scan, path, damaged);
  if (!usable) return usable.error();
  if (!*usable) return std::vector<matcher::Tag>{};
  if (auto st = identities.add(*scan.header, path); !st) return st.error();
  auto object = recorder::clip_object(*scan.header, path.string());
  if (!object) return object.error();
  return matcher::tag_frames(file.name, frames, interval, &*object);
}

}  // namespace

core::Result<std::vector<matcher::Tag>> tags_from_clips(const std::string& dir, std::uint32_t interval, Takes takes,
                                                        TakeSelection* selection) {
  auto chosen = select_takes(dir, takes);
  if (!chosen) return chosen.error();
  TakeIdentities identities;
  std::vector<matcher::Tag> all;
  for (const TakeFile& f : chosen->files) {
    auto t = tags_of_clip(f, interval, identities, chosen->damaged);
    if (!t) return t.error();
    all.insert(all.end(), std::make_move_iterator(t->begin()), std::make_move_iterator(t->end()));
  }
  *selection = std::move(*chosen);
  return all;
}

}  // namespace graspd::tools
