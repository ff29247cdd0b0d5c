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

std::string row(std::string_view zone, std::string_view method, const Metrics& m) {
  char buf[200];
  const bool any = m.frames > 0;
  std::snprintf(buf, sizeof buf, "%-7s %-18s %8zu %14s %13s %9s %11s\n", std::string(zone).c_str(),
                std::string(method).c_str(), m.frames, any ? fmt("%.2f", m.joint_angle_deg).c_str() : "-",
                any ? fmt("%.1f", m.fingertip_mm).c_str() : "-", any ? fmt("%.3f", m.cf_error).c_str() : "-",
                m.flicker_per_s ? fmt("%.2f", *m.flicker_per_s).c_str() : "-");
  return buf;
}

nlohmann::json metrics_json(const Metrics& m) {
  nlohmann::json j = {{"frames", m.frames}, {"seconds", m.seconds}, {"changes", m.changes}};
  const bool any = m.frames > 0;
  j["joint_angle_deg"] = any ? nlohmann::json(m.joint_angle_deg) : nlohmann::json(nullptr);
  j["fingertip_mm"] = any ? nlohmann::json(m.fingertip_mm) : nlohmann::json(nullptr);
  j["cf_error"] = any ? nlohmann::json(m.cf_error) : nlohmann::json(nullptr);
  j["flicker_per_s"] = m.flicker_per_s ? nlohmann::json(*m.flicker_per_s) : nlohmann::json(nullptr);
  return j;
}

double threshold_of(const matcher::EvalOptions& o) {
  return o.live.threshold < 0 ? o.tree.default_threshold : o.live.threshold;
}

}  // namespace

std::string eval_table(const EvalReport& r, const EvalRun& run) {
  const matcher::EvalOptions& o = run.options;
  char head[400];
  std::snprintf(head, sizeof head,
                "eval %s: holdout %s, %zu clips of %zu subjects, %zu folds (%.0f tags a tree), %zu frames scored "
                "(%zu stale skipped); interval %u, threshold %.2f, blend %.0f ms, switch margin %.3f, box margin %.3f m; "
                "%.1f s\n",
                run.clips_dir.c_str(), std::string(matcher::holdout_name(r.holdout)).c_str(), r.clips, r.subjects,
                r.folds, r.training_tags_mean, r.frames, r.unscored_frames, o.interval, threshold_of(o),
                static_cast<double>(o.live.blend_time_ns) * 1e-6, o.live.switch_margin, run.box_margin_m, run.elapsed_s);
  std::string out = head;
  char cols[200];
  std::snprintf(cols, sizeof cols, "%-7s %-18s %8s %14s %13s %9s %11s\n", "zone", "method", "frames", "joint-deg",
                "fingertip-mm", "cf-error", "flicker/s");
  out += cols;
  for (const auto& m : r.methods) out += row("all", matcher::method_name(m.method), m.all);
  for (int z = 0; z < matcher::kZoneCount; ++z) {
    for (const auto& m : r.methods) {
      out += row(matcher::zone_name(static_cast<matcher::Zone>(z)), matcher::method_name(m.method), m.zones[z]);
    }
  }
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
      {"frames", r.frames},
      {"stale_frames", r.unscored_frames},
      {"training_tags_mean", r.training_tags_mean},
      {"interval", o.interval},
      {"threshold", threshold_of(o)},
      {"blend_ms", static_cast<double>(o.live.blend_time_ns) * 1e-6},
      {"switch_margin", o.live.switch_margin},
      {"baseline_fraction", o.baseline_fraction},
      {"box_margin_m", run.box_margin_m},
      {"wrist_fit_rms_max_mm", r.wrist_fit_rms_max_m * 1000.0},
      {"elapsed_s", run.elapsed_s},
  };
  nlohmann::json methods = nlohmann::json::array();
  for (const auto& m : r.methods) {
    nlohmann::json zones = nlohmann::json::object();
    for (int z = 0; z < matcher::kZoneCount; ++z) {
      zones[std::string(matcher::zone_name(static_cast<matcher::Zone>(z)))] = metrics_json(m.zones[z]);
    }
    methods.push_back({{"method", std::string(matcher::method_name(m.method))}, {"all", metrics_json(m.all)},
                       {"zones", zones}});
  }
  j["methods"] = methods;
  return j;
}

}  // namespace graspd::tools
