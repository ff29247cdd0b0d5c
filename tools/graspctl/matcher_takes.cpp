// Choosing the clips of a directory for tree build and eval: session folders, final takes by the manifest, names.
#include "tools/graspctl/matcher_takes.hpp"

#include <algorithm>
#include <set>

#include "graspd/v1/clip.pb.h"
#include "recorder/clip_reader.hpp"
#include "recorder/session_manifest.hpp"

namespace graspd::tools {

namespace {

namespace fs = std::filesystem;

// "<trial>-rN" → {trial, N}; anything else is take 1 of a trial named by the whole stem.
std::pair<std::string, unsigned> trial_and_take(const std::string& stem) {
  const auto r = stem.rfind("-r");
  if (r == std::string::npos || r == 0 || r + 2 >= stem.size()) return {stem, 1};
  unsigned n = 0;
  for (std::size_t i = r + 2; i < stem.size(); ++i) {
    if (stem[i] < '0' || stem[i] > '9' || n > 100000) return {stem, 1};
    n = n * 10 + static_cast<unsigned>(stem[i] - '0');
  }
  return n >= 2 ? std::pair{stem.substr(0, r), n} : std::pair{stem, 1u};
}

std::vector<fs::path> clips_in(const fs::path& d, std::error_code& ec) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(d, ec)) {
    if (e.is_regular_file() && e.path().extension() == ".clip") out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Without a manifest (or for clips it does not list): per trial, the take with the highest number.
void latest_takes(const std::vector<fs::path>& clips, std::vector<fs::path>& keep, std::size_t& superseded) {
  std::map<std::string, std::pair<unsigned, fs::path>> best;
  for (const fs::path& p : clips) {
    const auto [trial, take] = trial_and_take(p.stem().string());
    auto [it, fresh] = best.try_emplace(trial, take, p);
    if (!fresh) {
      ++superseded;
      if (take > it->second.first) it->second = {take, p};
    }
  }
  for (const auto& [trial, take] : best) keep.push_back(take.second);
}

core::Status select_folder(const fs::path& folder, const std::vector<fs::path>& clips, TakeSelection& out,
                           std::vector<fs::path>& keep) {
  std::error_code ec;
  if (!fs::exists(folder / recorder::kManifestFile, ec)) {
    latest_takes(clips, keep, out.superseded);
    return core::Ok{};
  }
  auto manifest = recorder::load_manifest(folder.string());
  if (!manifest) return core::make_error((folder / recorder::kManifestFile).string() + ": " + manifest.error().message);
  std::set<std::string> finals;
  for (const recorder::ManifestTrial& t : manifest->trials) {
    if (t.status != "complete" || t.clip.empty()) continue;
    if (!fs::is_regular_file(folder / t.clip, ec)) {
      return core::make_error((folder / recorder::kManifestFile).string() + ": trial " + t.trial_id +
                              ": its final take " + (folder / t.clip).string() + " is missing");
    }
    finals.insert(t.clip);
  }
  std::vector<fs::path> unlisted;
  for (const fs::path& p : clips) {
    const std::string file = p.filename().string();
    const recorder::ManifestTrial* t = manifest->find(trial_and_take(p.stem().string()).first);
    if (finals.count(file)) {
      keep.push_back(p);
    } else if (t == nullptr) {
      unlisted.push_back(p);
    } else if (t->status == "complete") {
      ++out.superseded;
    } else {
      ++out.not_final;
    }
  }
  latest_takes(unlisted, keep, out.superseded);
  return core::Ok{};
}

std::string plural(std::size_t n, const std::string& one, const std::string& many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

}  // namespace

std::optional<Takes> takes_from_name(const std::string& name) {
  if (name == "final") return Takes::final_only;
  if (name == "all") return Takes::all;
  return std::nullopt;
}

std::string TakeSelection::summary() const {
  std::string s;
  if (superseded > 0) {
    s = plural(superseded, "superseded take", "superseded takes") + " (an earlier take of a redone trial)";
  }
  if (not_final > 0) {
    s += (s.empty() ? "" : ", ") + plural(not_final, "take", "takes") + " of trials whose final take is not complete";
  }
  if (!damaged.empty()) {
    std::string which;
    for (const std::string& d : damaged) which += (which.empty() ? "" : " | ") + d;
    s += (s.empty() ? "" : ", ") + plural(damaged.size(), "damaged clip", "damaged clips") + " (" + which +
         "; `graspctl clip verify FILE` names the damage)";
  }
  return s.empty() ? s : "skipped " + s;
}

core::Result<bool> usable_take(const recorder::ClipScan& scan, const fs::path& path,
                               std::vector<std::string>& damaged) {
  if (!scan.header) return core::make_error(path.string() + ": not a clip: " + recorder::damage_text(scan));
  if (!scan.first_bad) return true;
  damaged.push_back(path.string() + ": " + recorder::damage_text(scan));
  return false;
}

core::Result<TakeSelection> select_takes(const std::string& dir, Takes takes) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return core::make_error(dir + ": not a directory");
  std::string root = dir;
  while (root.size() > 1 && root.back() == '/') root.pop_back();  // "x/": its files' parent is "x"
  std::vector<fs::path> folders{fs::path(root)};
  for (const auto& e : fs::directory_iterator(root, ec)) {
    if (e.is_directory()) folders.push_back(e.path());
  }
  if (ec) return core::make_error(dir + ": " + ec.message());
  TakeSelection out;
  std::vector<fs::path> keep;
  std::map<fs::path, std::string> prefix;  // folder → the names' prefix: "" for DIR itself, "<folder>/" below it
  for (const fs::path& folder : folders) {
    prefix[folder] = folder == folders.front() ? "" : folder.filename().string() + "/";
  }
  for (const fs::path& folder : folders) {
    const std::vector<fs::path> clips = clips_in(folder, ec);
    if (ec) return core::make_error(folder.string() + ": " + ec.message());
    if (clips.empty()) continue;
    if (takes == Takes::all) {
      keep.insert(keep.end(), clips.begin(), clips.end());
    } else if (auto st = select_folder(folder, clips, out, keep); !st) {
      return st.error();
    }
  }
  if (keep.empty() && out.superseded + out.not_final == 0) {
    return core::make_error(dir + ": no .clip files in it or in its subfolders");
  }
  if (keep.empty()) return core::make_error(dir + ": no final take to read (" + out.summary() + ")");
  std::sort(keep.begin(), keep.end());
  for (const fs::path& p : keep) out.files.push_back({p, prefix[p.parent_path()] + p.stem().string()});
  return out;
}

core::Status TakeIdentities::add(const v1::ClipHeader& h, const std::filesystem::path& path) {
  if (h.session_id().empty() || h.clip_name().empty()) return core::Ok{};
  const std::string key = h.session_id() + "\n" + h.clip_name() + "\n" + std::to_string(h.start_host_ns());
  const auto [it, fresh] = seen_.try_emplace(key, path);
  if (fresh) return core::Ok{};
  return core::make_error(it->second.string() + " and " + path.string() + " are the same take (session " +
                          h.session_id() + ", take " + h.clip_name() + "): a session folder copied twice? Keep one");
}

std::string trial_key(const v1::ClipHeader& h, const std::string& take_name) {
  std::string trial = h.trial_id();
  if (trial.empty()) trial = trial_and_take(fs::path(take_name).filename().string()).first;
  return "trial " + trial + " of subject " + h.subject_id() + " with object '" + h.object_name() + "'";
}

}  // namespace graspd::tools
