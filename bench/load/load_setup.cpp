// graspd_load's two setups (see load_setup.hpp).
#include "load_setup.hpp"

#include <chrono>
#include <filesystem>
#include <iostream>
#include <stdexcept>

#include <fmt/format.h>

#include "core/subject.hpp"
#include "drivers/sim/subject_gen.hpp"
#include "load_clock.hpp"
#include "load_tree.hpp"
#include "matcher/move_tree.hpp"
#include "matcher/synthetic.hpp"

namespace graspd::bench {

namespace {

namespace sim = drivers::sim;

constexpr int kLiveAttempts = 3;        // per angle: 12 live trials a pass, looping
constexpr std::uint64_t kLiveSeed = 1;  // as `graspctl emulate subject` by default

std::string save_tree(const std::string& work_dir, std::size_t requested, std::vector<matcher::Tag> tags,
                      std::size_t* built = nullptr) {
  const std::string path = (std::filesystem::path(work_dir) / "tree.gmt").string();
  const auto t0 = std::chrono::steady_clock::now();
  auto tree = matcher::MoveTree::build(std::move(tags));
  if (!tree) throw std::runtime_error("tree: " + tree.error().message);
  const double build_s = seconds_since(t0);
  if (auto st = tree->save(path); !st) throw std::runtime_error("tree: " + st.error().message);
  std::cout << fmt::format("tree: {} tags ({} requested), {} clips, MoveTree::build {:.2f} s -> {}\n", tree->size(),
                           requested, tree->clip_count(), build_s, path);
  if (built) *built = tree->size();
  return path;
}

}  // namespace

LoadSetup synthetic_setup(const std::string& work_dir, std::size_t tags) {
  LoadSetup s;
  s.motion = synthetic_motion();
  s.object = {"load-box", {0.40, -0.06, -0.25}, {0.3, 0.3, 0.3}};
  const auto t0 = std::chrono::steady_clock::now();
  auto made = matcher::synthetic_tags(tags, 42);
  std::cout << fmt::format("tree: synthetic (random walks in joint space, seed 42): {} tags made in {:.2f} s\n",
                           made.size(), seconds_since(t0));
  s.tree_path = save_tree(work_dir, tags, std::move(made));
  return s;
}

LoadSetup sim_setup(const std::string& work_dir, std::size_t tags, const std::string& subject_file) {
  auto subject = core::load_subject(subject_file);
  if (!subject) throw std::runtime_error("sim: " + subject.error().message);
  sim::GraspObject object = sim::object_for(*subject);
  object.margin_m = kSimGraspMargin_m;
  const std::vector<sim::TrialSpec> specs = sim::protocol_trials(object, kLiveAttempts, kLiveSeed);
  auto seq = sim::TrialSequence::create(*subject, sim::SubjectStyle{}, specs, true);
  if (!seq) throw std::runtime_error("sim: " + subject_file + ": live trials: " + seq.error().message);
  LoadSetup s;
  s.live = std::make_unique<sim::TrialSequence>(std::move(*seq));
  s.motion = sim_motion(*s.live);
  s.object = {"box-60mm", object.center_m, object.size_m, object.margin_m};
  SimTreeInput in;
  in.subject = *subject;
  in.object = object;
  in.tags = tags;
  for (const sim::TrialSpec& t : specs) in.live_seeds.push_back(t.seed);
  // The builder leaves out tags identical to another (a still arm at rest gives many), so the first tree comes
  // out smaller than asked; a second pass makes as many more as that took, so the tree holds about `tags`.
  for (int pass = 0; pass < 2; ++pass) {
    const auto t0 = std::chrono::steady_clock::now();
    SimTreeTags made = sim_tree_tags(in);
    std::cout << fmt::format("tree: simulated {} ({} sessions, {} clips, none of the {} live trials; {} stale frames, "
                             "{} bytes rejected by the codecs): {} tags made in {:.2f} s (simulation, codecs, "
                             "fusion, tagging)\n",
                             subject->id, made.sessions, made.clips, specs.size(), made.stale_frames,
                             made.rejected_bytes, made.tags.size(), seconds_since(t0));
    std::size_t built = 0;
    s.tree_path = save_tree(work_dir, tags, std::move(made.tags), &built);
    if (built == 0 || built >= tags * 99 / 100) break;
    in.tags = static_cast<std::size_t>(static_cast<double>(in.tags) * static_cast<double>(tags) /
                                       static_cast<double>(built) * 1.01);
  }
  return s;
}

}  // namespace graspd::bench
