// graspctl eval's report: the table it prints and the JSON it writes.
#include <cstdio>

#include "tools/graspctl/matcher_eval.hpp"

namespace graspd::tools {

namespace {

using matcher::EvalReport;
using matcher::Metrics;

std::string fmt(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

// `width`: of the first column (7 for zones, 17 for paths and objects).
std::string row(std::string_view zone, std::string_view method, const Metrics& m, int width = 7) {
  char buf[240];
  const bool any = m.frames > 0;
  std::snprintf(buf, sizeof buf, "%-*s %-18s %8zu %14s %13s %9s %11s %11s %10s\n", width, std::string(zone).c_str(),
                std::string(method).c_str(), m.frames, any ? fmt("%.2f", m.joint_angle_deg).c_str() : "-",
                m.fingertip_frames ? fmt("%.1f", m.fingertip_mm).c_str() : "-",
                any ? fmt("%.3f", m.cf_error).c_str() : "-",
                m.flicker_per_s ? fmt("%.2f", *m.flicker_per_s).c_str() : "-",
                m.clip_flicker_per_s ? fmt("%.2f", *m.clip_flicker_per_s).c_str() : "-",
                m.jerk_frames && m.recorded_jerk_rad_s3 > 0
                    ? fmt("%.2f", m.jerk_rad_s3 / m.recorded_jerk_rad_s3).c_str() : "-");
  return buf;
}

// The column names under a table whose first column is `first`, `width` wide.
std::string columns(const char* first, int width) {
  char cols[240];
  std::snprintf(cols, sizeof cols, "%-*s %-18s %8s %14s %13s %9s %11s %11s %10s\n", width, first, "method", "frames",
                "joint-deg", "fingertip-mm", "cf-error", "flicker/s", "clip-chg/s", "jerk-x");
  return cols;
}

// Rows by one split of the frames (`count` parts, `name(i)`) and method (`of(method, i)`: that part's metrics).
template <class Name, class Of>
std::string split_table(const EvalReport& r, const char* first, int count, Name name, Of of) {
  std::string out = "\n" + columns(first, 17);
  for (int i = 0; i < count; ++i) {
    for (const auto& m : r.methods) out += row(name(i), matcher::method_name(m.method), of(m, i), 17);
  }
  return out;
}

nlohmann::json metrics_json(const Metrics& m) {
  nlohmann::json j = {{"frames", m.frames}, {"seconds", m.seconds}, {"changes", m.changes}};
  const bool any = m.frames > 0;
  j["joint_angle_deg"] = any ? nlohmann::json(m.joint_angle_deg) : nlohmann::json(nullptr);
  j["fingertip_mm"] = m.fingertip_frames ? nlohmann::json(m.fingertip_mm) : nlohmann::json(nullptr);
  j["cf_error"] = any ? nlohmann::json(m.cf_error) : nlohmann::json(nullptr);
  j["flicker_per_s"] = m.flicker_per_s ? nlohmann::json(*m.flicker_per_s) : nlohmann::json(nullptr);
  j["clip_changes"] = m.clip_changes;
  j["clip_flicker_per_s"] = m.clip_flicker_per_s ? nlohmann::json(*m.clip_flicker_per_s) : nlohmann::json(nullptr);
  j["fallback_frames"] = m.fallback_frames;
  j["no_tag_within_tau_frames"] = m.no_tag_within_tau_frames;
  j["jerk_frames"] = m.jerk_frames;
  j["jerk_rad_s3"] = m.jerk_frames ? nlohmann::json(m.jerk_rad_s3) : nlohmann::json(nullptr);
  j["recorded_jerk_rad_s3"] = m.jerk_frames ? nlohmann::json(m.recorded_jerk_rad_s3) : nlohmann::json(nullptr);
  j["jerk_ratio"] = m.jerk_frames && m.recorded_jerk_rad_s3 > 0 ? nlohmann::json(m.jerk_rad_s3 / m.recorded_jerk_rad_s3)
                                                                : nlohmann::json(nullptr);
  return j;
}

std::string share(std::size_t part, std::size_t whole) {
  return whole ? fmt("%.3f", static_cast<double>(part) / static_cast<double>(whole)) : "-";
}

// Per method: the share of frames answered by a fallback, of which with no tag within τ, and the clip flicker.
std::string summary_table(const EvalReport& r) {
  std::string out = "\n";
  char buf[200];
  std::snprintf(buf, sizeof buf, "%-18s %9s %18s %16s\n", "method", "fallback", "no-tag-within-tau", "clip-flicker/s");
  out += buf;
  for (const auto& m : r.methods) {
    if (!matcher::has_choice(m.method)) continue;
    std::snprintf(buf, sizeof buf, "%-18s %9s %18s %16s\n", std::string(matcher::method_name(m.method)).c_str(),
                  share(m.all.fallback_frames, m.all.frames).c_str(),
                  share(m.all.no_tag_within_tau_frames, m.all.frames).c_str(),
                  m.all.clip_flicker_per_s ? fmt("%.2f", *m.all.clip_flicker_per_s).c_str() : "-");
    out += buf;
  }
  return out;
}

// Rows per path of the move tree's query (main, no-tag-within-tau, cf-band-empty) and method.
std::string path_table(const EvalReport& r) {
  return split_table(
      r, "path", matcher::kPathCount, [](int p) { return matcher::path_name(static_cast<matcher::Path>(p)); },
      [](const auto& m, int p) -> const Metrics& { return m.paths[p]; });
}

// Rows per band call (nearest-neighbour's choice in or outside the zone's band) and method.
std::string band_table(const EvalReport& r) {
  return split_table(
      r, "band", matcher::kBandCallCount,
      [](int b) { return matcher::band_call_name(static_cast<matcher::BandCall>(b)); },
      [](const auto& m, int b) -> const Metrics& { return m.band_calls[b]; });
}

// Rows per object (clip header's object name) and method.
std::string object_table(const EvalReport& r) {
  std::string out = "\n" + columns("object", 17);
  for (const auto& o : r.objects) {
    for (int m = 0; m < matcher::kMethodCount; ++m) {
      out += row(o.object.empty() ? "-" : o.object, matcher::method_name(static_cast<matcher::Method>(m)),
                 o.methods[m], 17);
    }
  }
  return out;
}

double threshold_of(const matcher::EvalOptions& o) {
  return o.live.threshold < 0 ? o.tree.default_threshold : o.live.threshold;
}

}  // namespace

std::string eval_table(const EvalReport& r, const EvalRun& run) {
  const matcher::EvalOptions& o = run.options;
  char head[700];
  std::snprintf(head, sizeof head,
                "eval %s: holdout %s, %zu clips of %zu subjects, %zu folds (%.0f tags a tree), %zu frames scored "
                "(%zu stale skipped); interval %u, threshold %.2f, blend %.0f ms, switch margin %.3f, box margin %.3f m, "
                "near scale %.2f, bands far >= %g, near %g..%g, inside <= %g, weights %g,%g,%g; %.1f s\n",
                run.clips_dir.c_str(), std::string(matcher::holdout_name(r.holdout)).c_str(), r.clips, r.subjects,
                r.folds, r.training_tags_mean, r.frames, r.unscored_frames, o.interval, threshold_of(o),
                static_cast<double>(o.live.blend_time_ns) * 1e-6, o.live.switch_margin, run.box_margin_m,
                o.tree.zones.near_scale, o.tree.bands.far.lo, o.tree.bands.near.lo, o.tree.bands.near.hi,
                o.tree.bands.inside.hi, o.tree.weights.velocity, o.tree.weights.pole, o.tree.weights.forearm,
                run.elapsed_s);
  std::string out = head;
  if (!run.object_margins_m.empty()) {
    if (!out.empty() && out.back() == '\n') out.pop_back();  // the header's newline
    out += "; object margins";
    for (const auto& [name, m] : run.object_margins_m) out += " " + name + "=" + fmt("%.3f", m) + " m";
    out += "\n";
  }
  if (!run.skipped.empty() || run.trials != r.clips) {  // takes: said only when a trial has other takes
    if (!out.empty() && out.back() == '\n') out.pop_back();
    out += "; takes " + run.takes + ": " + std::to_string(r.clips) + " clips of " + std::to_string(run.trials) +
           " trials" + (run.skipped.empty() ? "" : ", " + run.skipped) + "\n";
  }
  out += columns("zone", 7);
  for (const auto& m : r.methods) out += row("all", matcher::method_name(m.method), m.all);
  for (int z = 0; z < matcher::kZoneCount; ++z) {
    for (const auto& m : r.methods) {
      out += row(matcher::zone_name(static_cast<matcher::Zone>(z)), matcher::method_name(m.method), m.zones[z]);
    }
  }
  out += summary_table(r);
  out += path_table(r);
  out += band_table(r);
  out += object_table(r);
  return out;
}

nlohmann::json eval_json(const EvalReport& r, const EvalRun& run) {
  const matcher::EvalOptions& o = run.options;
  nlohmann::json j = {
      {"clips_dir", run.clips_dir},
      {"holdout", std::string(matcher::holdout_name(r.holdout))},
      {"clips", r.clips},
      {"subjects", r.subjects},
      {"folds", r.folds},
      {"takes", {{"mode", run.takes}, {"trials", run.trials}, {"superseded_skipped", run.superseded},
                 {"not_final_skipped", run.not_final}, {"damaged_skipped", run.damaged}}},
      {"frames", r.frames},
      {"stale_frames", r.unscored_frames},
      {"training_tags_mean", r.training_tags_mean},
      {"interval", o.interval},
      {"threshold", threshold_of(o)},
      {"blend_ms", static_cast<double>(o.live.blend_time_ns) * 1e-6},
      {"switch_margin", o.live.switch_margin},
      {"baseline_fraction", o.baseline_fraction},
      {"box_margin_m", run.box_margin_m},
      {"object_margins_m", run.object_margins_m},
      {"near_scale", o.tree.zones.near_scale},
      {"bands", {{"far_min", o.tree.bands.far.lo}, {"near_min", o.tree.bands.near.lo},
                 {"near_max", o.tree.bands.near.hi}, {"inside_max", o.tree.bands.inside.hi}}},
      {"weights", {o.tree.weights.velocity, o.tree.weights.pole, o.tree.weights.forearm}},
      {"wrist_fit_rms_max_mm", r.wrist_fit_rms_max_m * 1000.0},
      {"elapsed_s", run.elapsed_s},
  };
  nlohmann::json methods = nlohmann::json::array();
  for (const auto& m : r.methods) {
    nlohmann::json zones = nlohmann::json::object();
    for (int z = 0; z < matcher::kZoneCount; ++z) {
      zones[std::string(matcher::zone_name(static_cast<matcher::Zone>(z)))] = metrics_json(m.zones[z]);
    }
    nlohmann::json paths = nlohmann::json::object();
    for (int p = 0; p < matcher::kPathCount; ++p) {
      paths[std::string(matcher::path_name(static_cast<matcher::Path>(p)))] = metrics_json(m.paths[p]);
    }
    nlohmann::json bands = nlohmann::json::object();
    for (int b = 0; b < matcher::kBandCallCount; ++b) {
      bands[std::string(matcher::band_call_name(static_cast<matcher::BandCall>(b)))] = metrics_json(m.band_calls[b]);
    }
    methods.push_back({{"method", std::string(matcher::method_name(m.method))}, {"all", metrics_json(m.all)},
                       {"zones", zones}, {"paths", paths}, {"band_calls", bands}});
  }
  j["methods"] = methods;
  nlohmann::json objects = nlohmann::json::array();
  for (const auto& obj : r.objects) {
    nlohmann::json by_method = nlohmann::json::object();
    for (int m = 0; m < matcher::kMethodCount; ++m) {
      by_method[std::string(matcher::method_name(static_cast<matcher::Method>(m)))] = metrics_json(obj.methods[m]);
    }
    objects.push_back({{"object", obj.object}, {"clips", obj.clips}, {"methods", by_method}});
  }
  j["objects"] = objects;
  return j;
}

}  // namespace graspd::tools
