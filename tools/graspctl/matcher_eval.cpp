// graspctl eval: leave-one-out evaluation of the live matcher on a directory of sessions, beside two baselines.
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <set>

#include "matcher/frames_data.hpp"
#include "tools/graspctl/commands.hpp"
#include "tools/graspctl/matcher_cli.hpp"
#include "tools/graspctl/matcher_eval.hpp"

namespace graspd::tools {

namespace {

[[noreturn]] void fail(const std::string& message, int code = 1) {
  std::cerr << "graspctl eval: " << message << "\n";
  throw CLI::RuntimeError(code);
}

struct EvalArgs {
  std::string clips;
  std::string frames;  // --frames FILE: imported frames (docs/frames-interchange.md) instead of clips
  std::string holdout;
  std::uint32_t interval = 10;
  double threshold = 0.6;
  double blend_ms = 150.0;
  double switch_margin = 0.05;
  double fraction = 0.1;
  double box_margin_m = 0.0;
  bool box_margin_given = false;  // --box-margin on the command line: instead of the clips' recorded margins
  std::vector<double> weights{1.0, 1.0, 1.0};
  matcher::BandParams bands;  // --far-min, --near-min, --near-max, --inside-max (as `tree build`)
  double near_scale = matcher::ZoneParams{}.near_scale;
  std::vector<std::string> object_margins;  // --object-margin NAME=METRES
  std::string json;
  std::string takes = "final";
  matcher::BlendParams blend;  // the blend method's parameters (as `tree build`)
};

matcher::ProgressFn progress_line(const char* what) {
  if (!stderr_is_terminal()) return {};
  return [what](std::size_t done, std::size_t total) {
    std::fprintf(stderr, "\reval: %s %zu/%zu", what, done, total);
    if (done >= total) std::fputc('\n', stderr);
    std::fflush(stderr);
  };
}

// --object-margin NAME=METRES, repeatable: the box margin of the clips whose header names that object.
std::map<std::string, double> parse_object_margins(const std::vector<std::string>& items) {
  std::map<std::string, double> out;
  for (const std::string& item : items) {
    const auto eq = item.find('=');
    double m = -1.0;
    std::size_t used = 0;
    try {
      if (eq != std::string::npos && eq > 0) m = std::stod(item.substr(eq + 1), &used);
    } catch (const std::exception&) {
      m = -1.0;
    }
    if (eq == std::string::npos || eq == 0 || used != item.size() - eq - 1 || !(m >= 0.0)) {
      fail("--object-margin: expected NAME=METRES (metres >= 0), got '" + item + "'", 2);
    }
    out[item.substr(0, eq)] = m;
  }
  return out;
}

// Each clip's grasp margin: --object-margin for its object, else --box-margin when given, else the margin its
// header records (0 in clips written before margins). The report names the non-zero margins by object that came
// from --object-margin or from the clips (a --box-margin applies to all and is reported on its own).
// An --object-margin for an object no clip has is refused, naming the objects the clips have.
void apply_margins(const EvalArgs& a, EvalRun& run, std::vector<matcher::EvalClip>& clips) {
  run.box_margin_m = a.box_margin_m;
  run.object_margins_m = parse_object_margins(a.object_margins);
  const std::map<std::string, double> overrides = run.object_margins_m;
  std::set<std::string> objects;
  for (const matcher::EvalClip& c : clips) objects.insert(c.object_name);
  for (const auto& [name, m] : overrides) {
    if (objects.count(name)) continue;
    std::string have;
    for (const std::string& o : objects) have += (have.empty() ? "'" : ", '") + o + "'";
    fail("--object-margin " + name + ": no clip in " + a.clips + " has object '" + name + "' (the clips' objects: " +
         have + ")", 2);
  }
  for (matcher::EvalClip& c : clips) {
    if (const auto it = overrides.find(c.object_name); it != overrides.end()) {
      c.object.margin_m = it->second;
    } else if (a.box_margin_given) {
      c.object.margin_m = a.box_margin_m;
    } else if (c.object.margin_m != 0.0) {
      double& reported = run.object_margins_m[c.object_name];
      reported = std::max(reported, c.object.margin_m);
    }
  }
}

// --json's file can be written: checked before the run, so a bad path fails in a moment, not after every fold.
// A file that was not there before is removed again.
void check_json_path(const std::string& path) {
  if (path.empty()) return;
  std::error_code ec;
  const bool existed = std::filesystem::exists(path, ec);
  {
    std::ofstream probe(path, std::ios::app);
    if (!probe) fail("--json " + path + ": cannot open for writing: " + std::strerror(errno));
  }
  if (!existed) std::filesystem::remove(path, ec);
}

// --frames FILE as eval's data: one clip a sequence, no hand models (matcher/frames_data.hpp).
core::Result<EvalData> frames_data(const std::string& path) {
  auto seqs = matcher::read_frames(path);
  if (!seqs) return seqs.error();
  if (seqs->empty()) return core::make_error(path + ": no frames");
  auto d = matcher::eval_data_from_frames(*seqs);
  if (!d) return core::make_error(path + ": " + d.error().message);
  EvalData data;
  data.clips = std::move(d->clips);
  data.subjects = std::move(d->subjects);
  for (const matcher::EvalClip& c : data.clips) data.trials.push_back(c.id);
  return data;
}

void run_eval(const EvalArgs& a) {
  const auto holdout = matcher::holdout_from_name(a.holdout);
  if (!holdout) fail("--holdout: expected trial, subject, sequence or object, got '" + a.holdout + "'", 2);
  const auto takes = takes_from_name(a.takes);
  if (!takes) fail("--takes: expected final or all, got '" + a.takes + "'", 2);
  check_json_path(a.json);
  EvalRun run;
  run.clips_dir = a.frames.empty() ? a.clips : a.frames;
  run.takes = a.takes;
  matcher::EvalOptions& o = run.options;
  o.holdout = *holdout;
  o.interval = a.interval;
  if (a.weights.size() != 3) fail("--weights takes three numbers: velocity,pole,forearm", 2);
  o.tree.weights = {a.weights[0], a.weights[1], a.weights[2]};
  o.tree.bands = a.bands;
  o.tree.zones.near_scale = a.near_scale;
  o.tree.default_threshold = a.threshold;
  o.live.threshold = a.threshold;
  o.live.blend_time_ns = static_cast<core::Nanos>(a.blend_ms * 1e6);
  o.live.switch_margin = a.switch_margin;
  o.baseline_fraction = a.fraction;
  o.tree.blend = a.blend;
  if (auto st = matcher::check_blend(a.blend); !st) fail(st.error().message, 2);
  if (a.clips.empty() == a.frames.empty()) fail("give --clips DIR or --frames FILE (one of them)", 2);
  const auto t0 = std::chrono::steady_clock::now();
  auto data = a.frames.empty() ? load_eval_data(a.clips, *takes, progress_line("reading clips")) : frames_data(a.frames);
  if (!data) fail(data.error().message);
  apply_margins(a, run, data->clips);
  run.trials = std::set<std::string>(data->trials.begin(), data->trials.end()).size();
  run.superseded = data->superseded;
  run.not_final = data->not_final;
  run.damaged = data->damaged;
  run.skipped = data->skipped;
  if (!a.frames.empty() && o.holdout == matcher::Holdout::trial) o.holdout = matcher::Holdout::sequence;
  auto report = o.holdout == matcher::Holdout::trial
                    ? evaluate_by_trial(*data, o, progress_line("folds"))
                    : matcher::evaluate(data->clips, data->subjects, o, progress_line("folds"));
  if (!report) fail(run.clips_dir + ": " + report.error().message);
  run.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << eval_table(*report, run) << std::flush;
  if (!a.json.empty()) {
    std::ofstream out(a.json);
    if (!out) fail(a.json + ": cannot open for writing");
    out << eval_json(*report, run).dump(2) << "\n";
    if (!out) fail(a.json + ": write failed");
  }
}

constexpr const char* kEvalHelp =
    "Leave-one-out evaluation of the live matcher. CLIPS DIR holds recorder clips, in it (DIR/*.clip) or in "
    "session folders (DIR/*/*.clip, as `graspctl sim dataset` and `graspctl session` write them; `tree build` "
    "reads a directory the same way); by default (--takes final) only each trial's final take: the clip the "
    "folder's session.json names for a trial whose status is complete (without a manifest, a trial's latest "
    "<trial>-rN.clip); superseded takes (a redo supersedes them) and takes of trials not complete are skipped and "
    "counted in the report. Each clip is named by its path below DIR without .clip (the tags' clip); each clip "
    "header gives the subject (its subject file: the hand model), object box and grasp margin. A trial is one "
    "subject, object and trial id (angle and attempt): with --holdout trial each fold holds out every take of one "
    "trial (in every session of that subject and object) and builds the move tree from all other clips; with "
    "--holdout subject a fold holds out all of one subject's clips and builds it from the other subjects' clips "
    "only. Tags every --interval frames, as `tree build` does. graspd's live matcher (threshold, hysteresis, blending) then follows the held-out "
    "clip's frames in time order (arm components from consecutive frames, the header's object box grown by its "
    "grasp margin, see --object-margin; stale frames are skipped) and its blended handshape is compared with the recorded one at every frame: joint-angle error "
    "(mean |predicted - recorded| over the glove's joints, degrees), fingertip error (the predicted angles through "
    "the subject's hand model placed at the recorded wrist pose, which is fitted to the recorded keypoints; mean "
    "over the 5 fingertips, mm), cf error (|cf of the predicted hand - recorded cf|) and flicker (changes of the "
    "chosen tag, clip or interval, per second). Beside it, on the same frames: nearest-neighbour = the tag "
    "nearest on the 9-D arm feature with no cf pruning (every zone's band is the whole cf line), through the same "
    "live matcher (same hysteresis and blending); distance-only = no tags at all: closed = the mean handshape of "
    "the --baseline-fraction of training tags with the lowest cf, open = that of those with the highest cf, "
    "d_closed and d_open = the mean wrist-to-box distance of the same tags, and the hand = closed + s*(open - "
    "closed) with s = clamp((d - d_closed)/(d_open - d_closed), 0, 1) for the wrist's distance d to the object's "
    "box (grown by its grasp margin). The move tree's parameters (--weights, --far-min, --near-min, --near-max, --inside-max, --near-scale) "
    "have `tree build`'s names and meaning. Prints one row per zone (all, far, near, inside; the recorded wrist's "
    "zone) and method; then, per method, the share of frames the move tree answered by a fallback and the clip "
    "flicker (changes of the chosen clip per second: moving on to the next tag of the same clip is not one); then "
    "rows per path of the move tree's query at the frame (main, no-tag-within-tau: C1 fell back, cf-band-empty: "
    "C2 fell back), every method scored on those frames; then rows by whether nearest-neighbour's chosen tag lies "
    "in the recorded zone's cf band (nn-in-band) or outside it (nn-outside-band: the band overrides it); then "
    "rows per object (the clip header's object name). "
    "--json writes the same as JSON. Progress on stderr when it is a terminal.";

// The move tree's own parameters, with `graspctl tree build`'s names and meaning; the nearest-neighbour baseline
// takes the weights and the zones (it has no bands).
void add_tree_options(CLI::App& cmd, EvalArgs& a) {
  cmd.add_option("--weights", a.weights, "Arm distance weights velocity,pole,forearm (both trees)")->delimiter(',')
      ->expected(3)->capture_default_str();
  cmd.add_option("--far-min", a.bands.far.lo, "cf band of the far zone: cf >= this")->capture_default_str();
  cmd.add_option("--near-min", a.bands.near.lo, "cf band of the near zone: lower edge")->capture_default_str();
  cmd.add_option("--near-max", a.bands.near.hi, "cf band of the near zone: upper edge")->capture_default_str();
  cmd.add_option("--inside-max", a.bands.inside.hi, "cf band of the inside zone: cf <= this")->capture_default_str();
  cmd.add_option("--near-scale", a.near_scale, "Box scale about its centre that counts as near (of the box "
                 "grown by its grasp margin)")->capture_default_str()->check(CLI::NonNegativeNumber);
  add_blend_options(cmd, a.blend);
}

}  // namespace

void add_eval(CLI::App& app) {
  auto a = std::make_shared<EvalArgs>();
  auto* cmd = app.add_subcommand("eval", kEvalHelp);
  cmd->add_option("--clips", a->clips, "Directory of sessions (DIR/*.clip and DIR/*/*.clip, as `tree build`)");
  cmd->add_option("--frames", a->frames, "Imported frames (docs/frames-interchange.md, e.g. from `graspctl import`) "
                  "instead of --clips: one clip a sequence; no hand model, so fingertips are not scored and cf error "
                  "is that of each method's predicted cf; --holdout trial or sequence holds out one sequence");
  cmd->add_option("--holdout", a->holdout, "trial: a fold holds out every take of one trial (subject, object, "
                  "trial id), the tree from every other clip; sequence: one clip (an imported sequence) out; "
                  "subject: the tree from the other subjects' clips only; object: from the other objects' clips only")->required()->check(CLI::IsMember({"trial", "subject", "sequence", "object"}));
  cmd->add_option("--takes", a->takes, "final: each trial's final take only (its session.json's clip for a "
                  "complete trial, else its latest <trial>-rN.clip); all: every .clip (a trial's takes are still "
                  "held out together)")->capture_default_str()->check(CLI::IsMember({"final", "all"}));
  cmd->add_option("--interval", a->interval, "Frames between tags of the training clips")->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--threshold", a->threshold, "Arm threshold τ")->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--blend-ms", a->blend_ms, "Blend time of the live matcher (95% of a change), ms")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  cmd->add_option("--switch-margin", a->switch_margin, "Hysteresis: a new tag must be nearer by this arm distance")
      ->capture_default_str();
  cmd->add_option("--baseline-fraction", a->fraction, "Share of training tags that makes distance-only's open and "
                  "closed hands")->capture_default_str()->check(CLI::Range(0.001, 0.5));
  cmd->add_option("--box-margin", a->box_margin_m, "When given: every clip's grasp margin (metres), instead of the "
                  "one its header records (0 = the plain boxes); the zones and the distance-only hand use the "
                  "object box grown by the margin on every side")->check(CLI::NonNegativeNumber);
  cmd->add_option("--object-margin", a->object_margins, "NAME=METRES: the grasp margin of the clips whose header "
                  "names object NAME, instead of the recorded one or --box-margin (repeatable; a NAME no clip has is "
                  "refused)");
  add_tree_options(*cmd, *a);
  cmd->add_option("--json", a->json, "Also write the report as JSON to this file (checked to be writable before "
                  "the run)");
  cmd->callback([a, cmd] {
    a->box_margin_given = cmd->count("--box-margin") > 0;
    run_eval(*a);
  });
}

}  // namespace graspd::tools
