// Which clips `graspctl tree build` and `graspctl eval` read from a directory: DIR/*.clip and DIR/*/*.clip, each
// folder a session, by default only each trial's final take (the session manifest's), each clip named by its path.
#pragma once

#include <cstddef>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/result.hpp"

namespace graspd::v1 {
class ClipHeader;
}
namespace graspd::recorder {
struct ClipScan;
}

namespace graspd::tools {

enum class Takes { final_only, all };
std::optional<Takes> takes_from_name(const std::string& name);  // final | all

// A clip to read and the name its tags (tree build) or its eval clip take: its path below DIR without ".clip"
// (`S01-a00-t01-r2`, or `S01-box/S01-a00-t01` one folder down), unique because paths are.
struct TakeFile {
  std::filesystem::path path;
  std::string name;
};

struct TakeSelection {
  std::vector<TakeFile> files;  // in path order
  std::size_t superseded = 0;   // earlier takes of a trial whose final take is read (a redo supersedes them)
  std::size_t not_final = 0;    // takes of a trial the manifest does not call complete (incomplete, failed, ...)
  // Chosen clips left out when read because a chunk in them is bad: "PATH: bad chunk at offset O (REASON), ..."
  // (recorder::damage_text). Their frames would join across the damage; `graspctl clip verify` names it.
  std::vector<std::string> damaged;
  std::string summary() const;  // "" when nothing was skipped, else "skipped N superseded takes, ..."
};

// The .clip files of DIR and of each folder in it (one level). With Takes::final_only, per folder: when it holds a
// session.json, each trial's final take is the clip its manifest names for a trial whose status is complete (a
// named clip that is missing is an error); every other take of a trial the manifest lists is skipped (superseded
// when the trial is complete, not final otherwise); clips of trials it does not list count as in a folder without
// a manifest, where a trial's final take is its latest: `<trial>-rN.clip` supersedes `<trial>-rM.clip` (M < N)
// and `<trial>.clip` (take 1). Errors name the folder or file; no .clip at all is one.
core::Result<TakeSelection> select_takes(const std::string& dir, Takes takes);

// Whether a chosen clip's scan can be read for training or evaluation: an error (naming PATH, the offset and the
// reason) without a good header; false, with "PATH: <damage>" added to `damaged`, when a chunk is bad (its frames
// would join across the damage); true otherwise.
core::Result<bool> usable_take(const recorder::ClipScan& scan, const std::filesystem::path& path,
                               std::vector<std::string>& damaged);

// A take's identity from its header (session id, take name), to find two files that are the same take (a session
// folder copied twice): remembers each take's file, and the second file of a take is an error naming both.
class TakeIdentities {
 public:
  core::Status add(const v1::ClipHeader& header, const std::filesystem::path& path);

 private:
  std::map<std::string, std::filesystem::path> seen_;
};

// The trial a take belongs to, for holding out every take of it: subject, object and trial id (the trial id names
// the angle and attempt). Takes of one trial in two sessions of the same subject and object are one trial.
std::string trial_key(const v1::ClipHeader& header, const std::string& take_name);

}  // namespace graspd::tools
