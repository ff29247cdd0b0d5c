// `graspctl tree info TREE`: counts, bands, version, parameters and bounding boxes of a tree file.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>

#include "matcher/move_tree.hpp"
#include "tools/graspctl/commands.hpp"
#include "tools/graspctl/matcher_cli.hpp"

namespace graspd::tools {

namespace {

using namespace graspd::matcher;

void print_band(const char* name, const CfBand& b) {
  std::printf("  %-7s cf in [%g, %g]\n", name, b.lo, b.hi);
}

void print_info(const std::string& path, const MoveTree& t, double load_ms) {
  const TreeParams& p = t.params();
  const TreeStats s = t.stats();
  std::printf("tree %s\n", path.c_str());
  std::printf("version %s\n", t.version_hex().c_str());
  std::printf("file %zu bytes, KD indexes %zu bytes in memory, loaded in %.2f ms\n", s.file_bytes, s.index_bytes, load_ms);
  std::printf("tags %zu, clips %zu, hand angles %zu, keypoints %s\n", s.tags, s.clips, s.hand_angles,
              s.keypoints ? "yes" : "no");
  std::printf("parameters: interval %u, default threshold %g, weights velocity %g pole %g forearm %g, leaf size %u\n",
              p.interval, p.default_threshold, p.weights.velocity, p.weights.pole, p.weights.forearm, p.leaf_max_size);
  const BlendParams& b = p.blend;
  std::printf("format version %u, method %s (served by graspd unless its configuration names another)%s\n",
              t.format_version(), std::string(match_method_name(p.method)).c_str(),
              t.has_context() ? ", tags with context" : ", tags without context (blend unavailable)");
  std::printf("blend: arm candidates %u, neighbours %u, scales distance %g m approach %g m/s size %g m, distance cap "
              "%g m, softening %g, follow margin %g, search eps %g\n", b.arm_candidates, b.neighbours, b.distance_scale_m,
              b.approach_scale_mps, b.size_scale_m, b.distance_cap_m, b.softening, b.follow_margin, b.search_eps);
  std::printf("zones: inside = box x%g, near = box x%g about its centre, else far\n", p.zones.inside_scale,
              p.zones.near_scale);
  std::printf("bands:\n");
  print_band("far", p.bands.far);
  print_band("near", p.bands.near);
  print_band("inside", p.bands.inside);
  std::printf("indexes:\n");
  for (const TreeStats::Part& part : s.parts) {
    std::printf("  %-7s %-8s tags %zu (stored %zu..%zu), cf %g..%g, %zu nodes\n", part.role.c_str(), part.kind.c_str(),
                part.end - part.begin, part.begin, part.end, part.cf_min, part.cf_max, part.nodes);
  }
  if (s.tags > 0) {
    std::printf("cf range %g..%g\n", s.cf_min, s.cf_max);
    const char* names[] = {"velocity", "pole", "forearm"};
    for (int c = 0; c < 3; ++c) {
      std::printf("feature box %-8s", names[c]);
      for (int d = 0; d < 3; ++d) std::printf(" [%.4f, %.4f]", s.feature_min[3 * c + d], s.feature_max[3 * c + d]);
      std::printf("\n");
    }
  }
}

}  // namespace

void add_blend_options(CLI::App& cmd, BlendParams& b) {
  cmd.add_option("--arm-candidates", b.arm_candidates, "blend: C1, the tags nearest on the arm feature")
      ->capture_default_str();
  cmd.add_option("--neighbours", b.neighbours, "blend: C2, the best of C1 by arm and context, blended")
      ->capture_default_str();
  cmd.add_option("--distance-scale", b.distance_scale_m, "blend: a wrist-to-object distance difference (m) that "
                 "counts as 1 of arm distance")->capture_default_str();
  cmd.add_option("--approach-scale", b.approach_scale_mps, "blend: an approach speed difference (m/s) that counts "
                 "as 1")->capture_default_str();
  cmd.add_option("--size-scale", b.size_scale_m, "blend: an object size difference (m, smallest edge) that counts "
                 "as 1")->capture_default_str();
  cmd.add_option("--distance-cap", b.distance_cap_m, "blend: distances beyond this (m) compare as this")
      ->capture_default_str();
  cmd.add_option("--softening", b.softening, "blend: a tag's weight is 1 / (score + this)")->capture_default_str();
  cmd.add_option("--search-eps", b.search_eps, "blend: C1's KD search may return tags up to (1 + this) times the "
                 "true farthest candidate's distance (0: exact; faster when larger)")->capture_default_str();
  cmd.add_option("--follow-margin", b.follow_margin, "blend: the chosen clip is followed forward while its tag scores "
                 "within this of the best")->capture_default_str();
}

void add_tree_info(CLI::App& tree) {
  auto path = std::make_shared<std::string>();
  auto verify = std::make_shared<bool>(true);
  auto* cmd = tree.add_subcommand("info", "Print a tree file's counts, bands, version, parameters and bounding boxes");
  cmd->add_option("tree", *path, "Tree file")->required();
  cmd->add_flag("!--no-verify", *verify, "Skip the checksums of the bulk sections (faster on huge trees)");
  cmd->callback([path, verify] {
    const auto t0 = std::chrono::steady_clock::now();
    auto t = MoveTree::load(*path, *verify ? Verify::full : Verify::structure);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (!t) {
      std::cerr << "graspctl tree info: " << t.error().message << "\n";
      throw CLI::RuntimeError(1);
    }
    print_info(*path, t.value(), ms);
  });
}

}  // namespace graspd::tools
