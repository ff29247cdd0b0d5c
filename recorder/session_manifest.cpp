// Session manifest JSON encoding and its atomic rewrite.
#include "recorder/session_manifest.hpp"

#include <cmath>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

namespace graspd::recorder {
namespace {

using nlohmann::json;

template <class T>
bool get_key(const json& j, const char* key, T& out, std::string& error, const std::string& where) {
  const auto it = j.find(key);
  if (it == j.end()) {
    error = fmt::format("{}: missing key \"{}\"", where, key);
    return false;
  }
  try {
    out = it->get<T>();
  } catch (const json::exception&) {
    error = fmt::format("{}: key \"{}\" has the wrong type", where, key);
    return false;
  }
  return true;
}

bool parse_trial(const json& j, ManifestTrial& t, std::string& err, const std::string& where) {
  if (!j.is_object()) {
    err = where + ": not an object";
    return false;
  }
  return get_key(j, "trial_id", t.trial_id, err, where) && get_key(j, "clip", t.clip, err, where) &&
         get_key(j, "angle_deg", t.angle_deg, err, where) && get_key(j, "attempt", t.attempt, err, where) &&
         get_key(j, "status", t.status, err, where) && get_key(j, "frames", t.frames, err, where) &&
         get_key(j, "duration_ns", t.duration_ns, err, where) && get_key(j, "message", t.message, err, where);
}

json format_plan(const ManifestPlan& p) {
  return {{"subject_toml", p.subject_toml}, {"object_center_m", p.object_center_m},
          {"object_size_m", p.object_size_m}, {"angles_deg", p.angles_deg}, {"attempts", p.attempts},
          {"shuffle", p.shuffle}, {"seed", p.seed}, {"auto_trigger", p.auto_trigger},
          {"onset_speed_mps", p.onset_speed_mps}, {"offset_speed_mps", p.offset_speed_mps}};
}

bool parse_plan(const json& j, ManifestPlan& p, std::string& err) {
  const std::string where = "session manifest: plan";
  if (!j.is_object()) {
    err = where + ": not an object";
    return false;
  }
  return get_key(j, "subject_toml", p.subject_toml, err, where) &&
         get_key(j, "object_center_m", p.object_center_m, err, where) &&
         get_key(j, "object_size_m", p.object_size_m, err, where) &&
         get_key(j, "angles_deg", p.angles_deg, err, where) && get_key(j, "attempts", p.attempts, err, where) &&
         get_key(j, "shuffle", p.shuffle, err, where) && get_key(j, "seed", p.seed, err, where) &&
         get_key(j, "auto_trigger", p.auto_trigger, err, where) &&
         get_key(j, "onset_speed_mps", p.onset_speed_mps, err, where) &&
         get_key(j, "offset_speed_mps", p.offset_speed_mps, err, where);
}

// The optional keys: "object_margin_m" (absent in manifests written before it: 0), and a guided session's "state"
// and "plan".
bool parse_session_keys(const json& doc, SessionManifest& m, std::string& err) {
  if (doc.contains("object_margin_m")) {
    if (!get_key(doc, "object_margin_m", m.object_margin_m, err, "session manifest")) return false;
    if (!(std::isfinite(m.object_margin_m) && m.object_margin_m >= 0)) {
      err = fmt::format("session manifest: key \"object_margin_m\" is {}, expected a finite number >= 0",
                        m.object_margin_m);
      return false;
    }
  }
  if (doc.contains("state") && !get_key(doc, "state", m.state, err, "session manifest")) return false;
  if (!doc.contains("plan")) return true;
  m.plan.emplace();
  return parse_plan(doc.at("plan"), *m.plan, err);
}

}  // namespace

ManifestTrial* SessionManifest::find(std::string_view trial_id) {
  for (auto& t : trials) {
    if (t.trial_id == trial_id) return &t;
  }
  return nullptr;
}

const ManifestTrial* SessionManifest::find(std::string_view trial_id) const {
  return const_cast<SessionManifest*>(this)->find(trial_id);
}

void SessionManifest::upsert(const ManifestTrial& trial) {
  if (auto* t = find(trial.trial_id)) {
    *t = trial;
    return;
  }
  trials.push_back(trial);
}

std::string format_manifest(const SessionManifest& m) {
  json trials = json::array();
  for (const auto& t : m.trials) {
    trials.push_back({{"trial_id", t.trial_id}, {"clip", t.clip}, {"angle_deg", t.angle_deg},
                      {"attempt", t.attempt}, {"status", t.status}, {"frames", t.frames},
                      {"duration_ns", t.duration_ns}, {"message", t.message}});
  }
  json doc = {{"format", kManifestFormat}, {"session_id", m.session_id}, {"subject_id", m.subject_id},
              {"object_name", m.object_name}, {"object_margin_m", m.object_margin_m}, {"trials", trials}};
  if (!m.state.empty()) doc["state"] = m.state;
  if (m.plan) doc["plan"] = format_plan(*m.plan);
  return doc.dump(2) + "\n";
}

core::Result<SessionManifest> parse_manifest(std::string_view text) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    // e.byte is the 1-based position of the character that did not parse (text.size() + 1 at a truncation).
    const std::size_t at = e.byte == 0 ? 0 : e.byte - 1;
    return core::make_error(fmt::format("session manifest: not valid JSON at byte offset {} of {}{}", at, text.size(),
                                        at >= text.size() ? " (the file ends early: truncated?)" : ""));
  } catch (const json::exception& e) {  // e.g. out_of_range 406: a number too large for a double
    return core::make_error(fmt::format("session manifest: not valid JSON: {}", e.what()));
  }
  if (!doc.is_object()) return core::make_error("session manifest: not a JSON object");
  SessionManifest m;
  std::string err, format;
  if (!get_key(doc, "format", format, err, "session manifest")) return core::make_error(err);
  if (format != kManifestFormat) {
    return core::make_error(fmt::format("session manifest: key \"format\" is \"{}\", expected \"{}\"", format,
                                        kManifestFormat));
  }
  json trials;
  if (!get_key(doc, "session_id", m.session_id, err, "session manifest") ||
      !get_key(doc, "subject_id", m.subject_id, err, "session manifest") ||
      !get_key(doc, "object_name", m.object_name, err, "session manifest") ||
      !get_key(doc, "trials", trials, err, "session manifest")) {
    return core::make_error(err);
  }
  if (!trials.is_array()) return core::make_error("session manifest: key \"trials\" is not an array");
  for (std::size_t i = 0; i < trials.size(); ++i) {
    ManifestTrial t;
    if (!parse_trial(trials[i], t, err, fmt::format("session manifest: trials[{}]", i))) return core::make_error(err);
    m.trials.push_back(std::move(t));
  }
  if (!parse_session_keys(doc, m, err)) return core::make_error(err);
  return m;
}

core::Result<SessionManifest> load_manifest(const std::string& session_dir) {
  const std::string path = session_dir + "/" + std::string(kManifestFile);
  auto data = read_whole_file(path);
  if (!data) return data.error();
  auto m = parse_manifest(std::string_view(reinterpret_cast<const char*>(data->data()), data->size()));
  if (!m) return core::make_error(path + ": " + m.error().message);
  return m;
}

core::Status save_manifest(FileSystem& fs, const std::string& session_dir, const SessionManifest& manifest) {
  const std::string text = format_manifest(manifest);
  const std::string path = session_dir + "/" + std::string(kManifestFile);
  const core::Status st = write_file_atomically(
      fs, path, std::span(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
  if (!st) return core::make_error("session manifest " + path + ": " + st.error().message, st.error().code);
  return st;
}

}  // namespace graspd::recorder
