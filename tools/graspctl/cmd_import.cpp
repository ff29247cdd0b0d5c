// graspctl import: lab recordings → the frames interchange (docs/frames-interchange.md). The work is in
// importers/; this parses the options, writes the file and prints the importer's report on stderr.
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "importers/bvh_import.hpp"
#include "importers/qualisys_import.hpp"
#include "matcher/frames_io.hpp"
#include "tools/graspctl/commands.hpp"

namespace graspd::tools {
namespace {

struct ImportArgs {
  std::string input;
  std::string map;
  std::string output;
};

[[noreturn]] void fail(const std::string& cmd, const std::string& message) {
  std::cerr << "graspctl " << cmd << ": " << message << "\n";
  throw CLI::RuntimeError(1);
}

void finish(const std::string& cmd, const core::Result<importers::ImportResult>& r, const std::string& output) {
  if (!r) fail(cmd, r.error().message);
  if (auto st = matcher::write_frames(output, r->sequences); !st) fail(cmd, st.error().message);
  std::cerr << importers::format_report(r->report);
  std::cerr << "wrote " << output << "\n";
}

CLI::App* add_format(CLI::App& import, const char* name, const char* help, const std::shared_ptr<ImportArgs>& args,
                     const char* input_help, const char* map_help) {
  auto* cmd = import.add_subcommand(name, help);
  cmd->add_option("input", args->input, input_help)->required();
  cmd->add_option("--map", args->map, map_help)->required();
  cmd->add_option("-o,--output", args->output, "Frames interchange file to write (JSON lines, written atomically)")
      ->required();
  return cmd;
}

}  // namespace

void add_import_commands(CLI::App& app) {
  auto* import =
      app.add_subcommand("import",
                         "Import a lab recording into the frames interchange, split into its reach-to-grasp sequences; "
                         "the summary (sequences, frames, gaps interpolated, frames dropped) goes to stderr");
  import->require_subcommand(1);

  auto q = std::make_shared<ImportArgs>();
  add_format(*import, "qualisys",
             "Qualisys Track Manager TSV marker export (3D, mm) with a TOML marker map (importers/README.md)", q,
             "The .tsv export", "TOML marker map: which markers are shoulder, elbow, hand, fingers and object")
      ->callback([q] {
        if (stderr_is_terminal()) std::fprintf(stderr, "importing %s\n", q->input.c_str());
        finish("import qualisys", importers::import_qualisys_files(q->input, q->map), q->output);
      });

  auto b = std::make_shared<ImportArgs>();
  add_format(*import, "bvh",
             "BVH with per-finger joints (Vicon, Rokoko, Manus exports) with a TOML joint map (importers/README.md); "
             "a file without finger joints is refused",
             b, "The .bvh file",
             "TOML joint map: which joints are shoulder, elbow, wrist and each finger, and the object")
      ->callback([b] {
        if (stderr_is_terminal()) std::fprintf(stderr, "importing %s\n", b->input.c_str());
        finish("import bvh", importers::import_bvh_files(b->input, b->map), b->output);
      });
}

}  // namespace graspd::tools
