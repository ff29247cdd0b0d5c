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
#include "tools/graspctl/matcher_takes.hpp"

namespace graspd::tools {

void add_eval(CLI::App& app);  // matcher_eval.cpp

struct EvalData {
  std::vector<matcher::EvalClip> clips;  // in path order; id = the file's path below DIR without .clip
  std::vector<std::string> trials;       // per clip: its trial_key (subject, object, trial id)
  matcher::EvalSubjects subjects;        // from each clip header's subject file text
  std::size_t stale_frames = 0;
  std::size_t superseded = 0, not_final = 0;  // takes select_takes skipped
  std::size_t damaged = 0;                    // chosen clips left out for a bad chunk
  std::string skipped;                        // TakeSelection::summary()
};

// The clips select_takes(dir, takes) chooses: DIR/*.clip and DIR/*/*.clip (each folder a session, as `graspctl sim
// dataset` and `graspctl session` write them), by default each trial's final take. Each clip's header gives its
// subject, object box and the subject file its hand model is made from. Errors name the file; two files that are
// the same take are an error naming both.
core::Result<EvalData> load_eval_data(const std::string& dir, Takes takes, const matcher::ProgressFn& progress = {});

// Every clip of a trial (trial_key) in one fold: holdout=trial as the matcher's subject folds over trial keys,
// each trial's clips given the key as subject (and its subject's hand model under that key). The report then says
// holdout trial and the real subject count. For data with one clip a trial it is the same as Holdout::trial.
core::Result<matcher::EvalReport> evaluate_by_trial(const EvalData& data, const matcher::EvalOptions& options,
                                                    const matcher::ProgressFn& progress = {});

// What the report says about how it was run.
struct EvalRun {
  std::string clips_dir;
  matcher::EvalOptions options;
  double box_margin_m = 0.0;  // --box-margin
  // By object name: --object-margin's, and the clips' recorded non-zero margins (without --box-margin).
  std::map<std::string, double> object_margins_m;
  double elapsed_s = 0.0;
  std::string takes = "final";   // --takes
  std::size_t trials = 0;        // distinct trials (trial_key) among the clips
  std::size_t superseded = 0, not_final = 0, damaged = 0;
  std::string skipped;           // "" or "skipped N superseded takes ..."
};

// One header line, then the table: a row per zone (all, far, near, inside) and method, columns frames,
// joint-angle error (°), fingertip error (mm), cf error, flicker (changes of the chosen tag a second).
std::string eval_table(const matcher::EvalReport& report, const EvalRun& run);
nlohmann::json eval_json(const matcher::EvalReport& report, const EvalRun& run);

}  // namespace graspd::tools
