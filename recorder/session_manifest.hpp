// The session manifest: <session dir>/session.json, one JSON document listing the session's clips and the state
// of each trial. Rewritten whole and atomically (session.json.tmp, fsync, rename, fsync of the directory), so a
// crash leaves either the old or the new manifest, never a mix. Format: recorder/CLIP_FORMAT.md.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/result.hpp"
#include "recorder/file_sink.hpp"

namespace graspd::recorder {

inline constexpr std::string_view kManifestFile = "session.json";
inline constexpr std::string_view kManifestFormat = "graspd-session 1";

struct ManifestTrial {
  std::string trial_id;      // e.g. "S01-a30-t04"; also the clip's name
  std::string clip;          // file name in the session dir ("" until recording starts)
  double angle_deg = 0.0;
  std::uint32_t attempt = 0;
  std::string status;        // pending | recording | complete | incomplete | failed
  std::uint64_t frames = 0;
  std::int64_t duration_ns = 0;
  std::string message;       // why incomplete / failed, or the operator's note
};

// What a guided session needs to resume without its command line (key "plan"; optional: absent in manifests
// written by `graspctl sim dataset`).
struct ManifestPlan {
  std::string subject_toml;               // the subject file's text
  std::vector<double> object_center_m;    // 3
  std::vector<double> object_size_m;      // 3
  std::vector<int> angles_deg;
  std::uint32_t attempts = 0;
  bool shuffle = false;
  std::uint64_t seed = 0;
  bool auto_trigger = false;
  double onset_speed_mps = 0.0;
  double offset_speed_mps = 0.0;
};

struct SessionManifest {
  std::string session_id;
  std::string subject_id;
  std::string object_name;
  double object_margin_m = 0.0;            // key "object_margin_m", optional (absent = 0): the grasp margin, metres
  std::vector<ManifestTrial> trials;       // every planned trial, in recording order (pending ones too)
  std::string state;                       // key "state", optional: active | suspended | finished | aborted
  std::optional<ManifestPlan> plan;

  ManifestTrial* find(std::string_view trial_id);
  const ManifestTrial* find(std::string_view trial_id) const;
  void upsert(const ManifestTrial& trial);  // replaces the trial with the same id, else appends
};

std::string format_manifest(const SessionManifest& manifest);
core::Result<SessionManifest> parse_manifest(std::string_view text);  // errors name the key
core::Result<SessionManifest> load_manifest(const std::string& session_dir);
core::Status save_manifest(FileSystem& fs, const std::string& session_dir, const SessionManifest& manifest);

}  // namespace graspd::recorder
