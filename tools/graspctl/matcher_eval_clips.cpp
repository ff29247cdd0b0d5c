// graspctl eval: a directory of sessions (recorder clips) read into the evaluation's clips and hand models.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "core/subject.hpp"
#include "matcher/zones.hpp"
#include "recorder/clip_object.hpp"
#include "recorder/clip_reader.hpp"
#include "tools/graspctl/matcher_eval.hpp"

namespace graspd::tools {

namespace {

namespace fs = std::filesystem;

bool vec3_at(const google::protobuf::RepeatedField<double>& v, int i, core::Vec3& out) {
  if (v.size() < 3 * (i + 1)) return false;
  out = {v[3 * i], v[3 * i + 1], v[3 * i + 2]};
  return true;
}

// A frame without arm state or keypoints counts as stale: it can be neither tagged nor scored.
matcher::EvalFrame eval_frame(const v1::ClipFrame& f) {
  matcher::EvalFrame e;
  e.t_ns = f.t_ns();
  e.cf = f.cf();
  e.angles_rad.assign(f.hand_rad().begin(), f.hand_rad().end());
  bool ok = !f.stale() && vec3_at(f.shoulder(), 0, e.arm.shoulder_m) && vec3_at(f.elbow(), 0, e.arm.elbow_m) &&
            vec3_at(f.wrist(), 0, e.arm.wrist_m);
  for (int i = 0; i < 5; ++i) ok = ok && vec3_at(f.fingertips(), i, e.keypoints_m[i]);
  for (int i = 0; i < 3; ++i) ok = ok && vec3_at(f.palm(), i, e.keypoints_m[5 + i]);
  e.stale = !ok;
  return e;
}

core::Status add_subject(const fs::path& path, const v1::ClipHeader& h, EvalData& data) {
  if (data.subjects.find(h.subject_id()) != data.subjects.end()) return core::Ok{};
  if (h.subject_toml().empty()) return core::make_error(path.string() + ": header: subject_toml is empty");
  auto subject = core::parse_subject(h.subject_toml(), path.string() + " (header subject_toml)");
  if (!subject) return subject.error();
  auto model = core::HandModel::create(*subject);
  if (!model) return core::make_error(path.string() + ": " + model.error().message);
  data.subjects.emplace(h.subject_id(), matcher::EvalSubject{*model, subject->hand});
  return core::Ok{};
}

// A clip with a bad chunk is left out (its text in *damaged): its frames would join across the damage.
core::Status read_clip(const TakeFile& file, TakeIdentities& identities, EvalData& data,
                       std::vector<std::string>& damaged) {
  const fs::path& path = file.path;
  std::ifstream in(path, std::ios::binary);
  if (!in) return core::make_error(path.string() + ": cannot open for reading");
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  matcher::EvalClip clip;
  recorder::ScanVisitors visit;
  visit.on_frame = [&clip](const v1::ClipFrame& f, std::uint64_t) { clip.frames.push_back(eval_frame(f)); };
  const recorder::ClipScan scan = recorder::scan_clip(bytes, visit);
  const auto usable = usable_take(scan, path, damaged);
  if (!usable) return usable.error();
  if (!*usable) return core::Ok{};
  const v1::ClipHeader& h = *scan.header;
  auto object = recorder::clip_object(h, path.string());
  if (!object) return object.error();
  if (h.subject_id().empty()) return core::make_error(path.string() + ": header: subject_id is empty");
  if (auto st = add_subject(path, h, data); !st) return st;
  if (auto st = identities.add(h, path); !st) return st;
  clip.id = file.name;
  data.trials.push_back(trial_key(h, file.name));
  clip.subject = h.subject_id();
  clip.object_name = h.object_name();
  clip.object = *object;
  for (const matcher::EvalFrame& f : clip.frames) data.stale_frames += f.stale ? 1 : 0;
  data.clips.push_back(std::move(clip));
  return core::Ok{};
}

}  // namespace

core::Result<EvalData> load_eval_data(const std::string& dir, Takes takes, const matcher::ProgressFn& progress) {
  auto chosen = select_takes(dir, takes);
  if (!chosen) return chosen.error();
  EvalData data;
  TakeIdentities identities;
  const std::vector<TakeFile>& files = chosen->files;
  for (std::size_t i = 0; i < files.size(); ++i) {
    if (auto st = read_clip(files[i], identities, data, chosen->damaged); !st) return st.error();
    if (progress) progress(i + 1, files.size());
  }
  data.superseded = chosen->superseded;
  data.not_final = chosen->not_final;
  data.damaged = chosen->damaged.size();
  if (data.clips.empty()) return core::make_error(dir + ": no clip to evaluate (" + chosen->summary() + ")");
  data.skipped = chosen->summary();
  return data;
}

}  // namespace graspd::tools
