// graspctl eval's pieces outside the command itself: reading a directory of sessions into the evaluation's clips
// and hand models (matcher_eval_clips.cpp), and the report as a table and as JSON (matcher_eval_report.cpp).
#pragma once

#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "core/result.hpp"
#include "matcher/eval.hpp"

namespace graspd::tools {

void add_eval(CLI::App& app);  // matcher_eval.cpp

struct EvalData {
  std::vector<matcher::EvalClip> clips;  // in path order
  matcher::EvalSubjects subjects;        // from each clip header's subject file text
  std::size_t stale_frames = 0;
};

// DIR/*.clip and DIR/*/*.clip (one session folder per subject, as `graspctl sim dataset` writes them). Each clip's
// header gives its id (trial id), subject, object box and the subject file its hand model is made from. Errors name
// the file.
core::Result<EvalData> load_eval_data(const std::string& dir, const matcher::ProgressFn& progress = {});

// What the report says about how it was run.
struct EvalRun {
  std::string clips_dir;
  matcher::EvalOptions options;
  double box_margin_m = 0.0;  // --box-margin
  // By object name: --object-margin's, and the clips' recorded non-zero margins (without --box-margin).
  std::map<std::string, double> object_margins_m;
  double elapsed_s = 0.0;
};

// One header line, then the table: a row per zone (all, far, near, inside) and method, columns frames,
// joint-angle error (°), fingertip error (mm), cf error, flicker (changes of the chosen tag a second).
std::string eval_table(const matcher::EvalReport& report, const EvalRun& run);
nlohmann::json eval_json(const matcher::EvalReport& report, const EvalRun& run);

}  // namespace graspd::tools
