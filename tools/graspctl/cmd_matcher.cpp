// graspctl's move-tree commands: `tree build`, `tree info`, `match`, `eval` (matcher_info.cpp prints `tree info`;
// matcher_eval*.cpp is `eval`).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>

#include "matcher/frames_data.hpp"
#include "matcher/live_matcher.hpp"
#include "matcher/move_tree.hpp"
#include "matcher/tag_io.hpp"
#include "tools/graspctl/commands.hpp"
#include "tools/graspctl/matcher_cli.hpp"
#include "tools/graspctl/matcher_eval.hpp"

namespace graspd::tools {

namespace {

using namespace graspd::matcher;

[[noreturn]] void fail(const std::string& cmd, const std::string& message, int code = 1) {
  std::cerr << "graspctl " << cmd << ": " << message << "\n";
  throw CLI::RuntimeError(code);
}

struct BuildArgs {
  std::string clips_dir;
  std::string tags;
  std::string frames;
  std::string output;
  std::uint32_t interval = 10;
  std::string takes = "final";
  TreeParams params;
  std::vector<double> weights{1.0, 1.0, 1.0};
  std::string method;  // empty: blend when every tag has a context, else paper
};

// A one-line progress bar on stderr when it is a terminal; nothing otherwise.
ProgressFn terminal_progress(const std::string& what) {
  if (!stderr_is_terminal()) return {};
  return [what](std::size_t done, std::size_t total) {
    std::fprintf(stderr, "\r%s: %3.0f%%", what.c_str(), total ? 100.0 * static_cast<double>(done) / total : 100.0);
    if (done >= total) std::fputc('\n', stderr);
    std::fflush(stderr);
  };
}

core::Result<std::vector<Tag>> tags_of_frames(const std::string& path, std::uint32_t interval) {
  auto seqs = read_frames(path);
  if (!seqs) return seqs.error();
  return tags_from_frames(*seqs, interval);
}

void run_build(BuildArgs& a) {
  const int sources = !a.clips_dir.empty() + !a.tags.empty() + !a.frames.empty();
  if (sources != 1) fail("tree build", "give one of CLIPS_DIR, --tags FILE or --frames FILE", 2);
  if (a.weights.size() != 3) fail("tree build", "--weights takes three numbers: velocity,pole,forearm", 2);
  a.params.interval = a.interval;
  a.params.weights = {a.weights[0], a.weights[1], a.weights[2]};
  const std::string& source = !a.clips_dir.empty() ? a.clips_dir : (!a.tags.empty() ? a.tags : a.frames);
  if (stderr_is_terminal()) std::fprintf(stderr, "reading %s\n", source.c_str());
  const auto takes = takes_from_name(a.takes);
  if (!takes) fail("tree build", "--takes: expected final or all, got '" + a.takes + "'", 2);
  TakeSelection selection;
  auto tags = !a.clips_dir.empty() ? tags_from_clips(a.clips_dir, a.interval, *takes, &selection)
              : !a.tags.empty()    ? read_tags_file(a.tags)
                                   : tags_of_frames(a.frames, a.interval);
  if (!tags) fail("tree build", tags.error().message);
  if (const std::string skipped = selection.summary(); !skipped.empty()) {
    const std::size_t read = selection.files.size() - selection.damaged.size();
    std::fprintf(stderr, "tree build: %s: %zu %s read, %s\n", a.clips_dir.c_str(), read, read == 1 ? "clip" : "clips",
                 skipped.c_str());
  }
  const bool context = !tags->empty() && std::all_of(tags->begin(), tags->end(), [](const Tag& t) { return t.context.has_value(); });
  if (a.method.empty()) {
    a.params.method = context ? MatchMethod::blend : MatchMethod::paper;
    if (!context) {
      std::fprintf(stderr, "tree build: %s: not every tag has a context (distance, approach, object size), so the "
                   "tree serves the paper's method; tags from clips or --frames have one\n", source.c_str());
    }
  } else {
    a.params.method = *match_method_from_name(a.method);
  }
  const std::size_t n = tags->size();
  const auto t0 = std::chrono::steady_clock::now();
  auto tree = MoveTree::build(std::move(tags.value()), a.params, terminal_progress("building KD indexes"));
  if (!tree) fail("tree build", source + ": " + tree.error().message);
  if (auto st = tree->save(a.output); !st) fail("tree build", st.error().message);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (stderr_is_terminal()) {
    std::fprintf(stderr, "%s: %zu tags, %zu clips, version %s (%.2f s)\n", a.output.c_str(), tree->size(),
                 tree->clip_count(), tree->version_hex().c_str(), s);
    if (tree->size() < n) {
      std::fprintf(stderr, "%zu of the %zu tags left out: each has the arm feature and cf of a tag with a lower clip id "
                   "or frame, so no query could choose it\n", n - tree->size(), n);
    }
  }
}

void add_tree_build(CLI::App& tree) {
  auto a = std::make_shared<BuildArgs>();
  auto* cmd = tree.add_subcommand("build", "Build a move tree file from clips or from tag lines (JSON lines)");
  cmd->add_option("clips_dir", a->clips_dir, "Directory of recorder clips, read as `eval --clips` reads it: "
                  "DIR/*.clip and DIR/*/*.clip (each folder one session), tagged every --interval frames; each "
                  "tag's clip is the file's path below DIR without .clip (S01-a00-t01-r2, S01-box/S01-a00-t01)");
  cmd->add_option("--takes", a->takes, "final: each trial's final take only (the one its session.json names for "
                  "a complete trial, else its latest <trial>-rN.clip; superseded and not-complete takes are "
                  "skipped and counted on stderr); all: every .clip")->capture_default_str()
      ->check(CLI::IsMember({"final", "all"}));
  cmd->add_option("--tags", a->tags, "Tag interchange file (JSON lines, one tag a line)");
  cmd->add_option("--frames", a->frames, "Frames interchange file (docs/frames-interchange.md, e.g. from `graspctl "
                  "import`): tagged every --interval frames of each sequence, with context");
  cmd->add_option("-o,--output", a->output, "Tree file to write")->required();
  cmd->add_option("--interval", a->interval, "Frames between tags when tagging clips (recorded in the tree)")
      ->capture_default_str()->check(CLI::PositiveNumber);
  cmd->add_option("--threshold", a->params.default_threshold, "Default arm threshold τ stored in the tree")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  cmd->add_option("--weights", a->weights, "Arm distance weights velocity,pole,forearm")->delimiter(',')
      ->expected(3)->capture_default_str();
  cmd->add_option("--far-min", a->params.bands.far.lo, "cf band of the far zone: cf >= this")->capture_default_str();
  cmd->add_option("--near-min", a->params.bands.near.lo, "cf band of the near zone: lower edge")->capture_default_str();
  cmd->add_option("--near-max", a->params.bands.near.hi, "cf band of the near zone: upper edge")->capture_default_str();
  cmd->add_option("--inside-max", a->params.bands.inside.hi, "cf band of the inside zone: cf <= this")
      ->capture_default_str();
  cmd->add_option("--near-scale", a->params.zones.near_scale, "Box scale about its centre that counts as near")
      ->capture_default_str();
  cmd->add_option("--method", a->method, "What graspd serves from the tree (recorded in it): blend or paper "
                  "(matcher/PARAMETERS.md); default blend when every tag has a context, else paper")
      ->check(CLI::IsMember({"paper", "blend"}));
  add_blend_options(*cmd, a->params.blend);
  cmd->callback([a] { run_build(*a); });
}

struct MatchArgs {
  std::string tree;
  std::string input = "-";
  double threshold = -1.0;
  std::string method = "paper";
};

void run_match(const MatchArgs& a) {
  auto tree = MoveTree::load(a.tree, Verify::full);
  if (!tree) fail("match", tree.error().message);
  if (tree->empty()) fail("match", a.tree + ": the tree has no tags");
  std::ifstream file;
  if (a.input != "-") {
    file.open(a.input);
    if (!file) fail("match", a.input + ": cannot open for reading");
  }
  std::istream& in = a.input == "-" ? std::cin : file;
  const std::string source = a.input == "-" ? "<stdin>" : a.input;
  const bool flush_each = a.input == "-";
  const bool blend = a.method == "blend";
  if (blend && !tree->has_context()) fail("match", a.tree + ": --method blend needs a tree whose tags have a context");
  std::shared_ptr<const MoveTree> shared;
  std::unique_ptr<LiveMatcher> matcher;
  if (blend) {
    shared = std::make_shared<const MoveTree>(std::move(tree.value()));
    LiveParams lp;
    lp.method = MatchMethod::blend;
    matcher = std::make_unique<LiveMatcher>(shared, lp);
  }
  std::string line;
  for (std::size_t n = 1; std::getline(in, line); ++n) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    auto q = parse_query_line(line);
    if (!q) {
      std::cout.flush();
      fail("match", at_line(source, n, q.error()).message);
    }
    if (blend) {
      // One query alone: no previous frame, so its approach speed is 0; the answer is the best-scoring tag.
      matcher->reset();
      const Prediction p = matcher->update({q->arm, q->effector_m, q->object, 0});
      if (!p.valid) fail("match", at_line(source, n, core::make_error(p.error)).message);
      std::cout << format_answer_line({p.clip, p.frame, p.distance, p.zone, false}) << '\n';
    } else {
      const MatchAnswer ans = tree->match(q.value(), a.threshold);
      std::cout << format_answer_line(answer_line(tree.value(), ans)) << '\n';
    }
    if (flush_each) std::cout.flush();
  }
  std::cout.flush();
}

void add_match(CLI::App& app) {
  auto a = std::make_shared<MatchArgs>();
  auto* cmd = app.add_subcommand("match", "Answer match query lines (JSON lines) from a move tree: one answer line each");
  cmd->add_option("--tree", a->tree, "Tree file (graspctl tree build)")->required();
  cmd->add_option("--threshold", a->threshold, "Arm threshold τ (default: the tree's)")->check(CLI::NonNegativeNumber);
  cmd->add_option("input", a->input, "Query lines file, - for stdin")->capture_default_str();
  cmd->add_option("--method", a->method, "paper: the query of docs/tags-and-queries.md exactly (the contract); blend: the best-scoring "
                  "tag of the blend method for each query alone (approach speed 0)")
      ->capture_default_str()->check(CLI::IsMember({"paper", "blend"}));
  cmd->callback([a] { run_match(*a); });
}

}  // namespace

void add_matcher_commands(CLI::App& app) {
  auto* tree = app.add_subcommand("tree", "Build and inspect move trees");
  tree->require_subcommand(1);
  add_tree_build(*tree);
  add_tree_info(*tree);
  add_match(app);
  add_eval(app);
}

}  // namespace graspd::tools
