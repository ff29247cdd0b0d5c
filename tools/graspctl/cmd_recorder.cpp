// `graspctl clip list|info|verify|recover|replay|export|plot`: inspect, check, repair, replay and export recorded
// clips; and `graspctl session ...` (cmd_session.cpp), the guided recording sessions that write them.
#include <memory>

#include "tools/graspctl/commands.hpp"
#include "tools/graspctl/recorder_commands.hpp"

namespace graspd::tools {
namespace {

using namespace recorder_cli;

void run(int rc) {
  if (rc != 0) throw CLI::RuntimeError(rc);
}

void add_list(CLI::App& clip) {
  auto args = std::make_shared<ListArgs>();
  auto* cmd = clip.add_subcommand("list", "List a session directory's clips (.clip and unfinished .clip.partial) "
                                          "with their state, frames and duration");
  cmd->add_option("dir", args->dir, "Session directory")->capture_default_str();
  cmd->add_flag("--json", args->json, "One JSON object per clip");
  cmd->callback([args] { run(clip_list(*args)); });
}

void add_info(CLI::App& clip) {
  auto args = std::make_shared<InfoArgs>();
  auto* cmd = clip.add_subcommand("info", "Print a clip's header, chunk counts, duration, status and events. Past a bad chunk the "
                                          "reader picks up at the next good one and names each range it skipped. "
                                          "Exit 0 no bad chunk, 1 a bad chunk (or not a clip)");
  cmd->add_option("file", args->file, "Clip file")->required();
  cmd->add_flag("--json", args->json, "One JSON object");
  cmd->callback([args] { run(clip_info(*args)); });
}

void add_verify(CLI::App& clip) {
  auto args = std::make_shared<VerifyArgs>();
  auto* cmd = clip.add_subcommand("verify", "Check every chunk (CRC32C, record, footer counts); name each bad range "
                                            "by offset and what it cost in frames. Exit 0 all good, 1 a bad chunk, "
                                            "2 no footer");
  cmd->add_option("files", args->files, "Clip files")->required();
  cmd->add_flag("-q,--quiet", args->quiet, "Print only problems");
  cmd->callback([args] { run(clip_verify(*args)); });
}

void add_recover(CLI::App& clip) {
  auto args = std::make_shared<RecoverArgs>();
  auto* cmd = clip.add_subcommand("recover", "Turn a clip without footer (or with bad chunks) into a final clip "
                                             "holding every good chunk, those after the damage too (status "
                                             "incomplete, a RECOVERED event naming each skipped range)");
  cmd->add_option("file", args->file, "Unfinished clip (usually NAME.clip.partial)")->required();
  cmd->add_option("-o,--output", args->output, "Output clip (default: NAME.clip for NAME.clip.partial, "
                                               "else NAME.recovered.clip); never overwritten");
  cmd->add_flag("--keep-partial", args->keep_partial, "Keep the .clip.partial after recovering it");
  cmd->callback([args] { run(clip_recover(*args)); });
}

void add_export(CLI::App& clip) {
  auto args = std::make_shared<ExportArgs>();
  auto* cmd = clip.add_subcommand("export", "Export a clip's fused frames: --csv (one row a frame), --bvh "
                                            "(an arm-and-hand skeleton for Blender / MotionBuilder) or --xdf (an XDF "
                                            "file of the frames, device and marker streams, docs/xdf-export.md). A "
                                            "damaged clip is exported without the frames of its bad chunks, said on "
                                            "stderr, exit 1");
  cmd->add_option("file", args->file, "Clip file")->required();
  cmd->add_option("-o,--output", args->output, "Output file, - for stdout (--xdf: a file)")->capture_default_str();
  auto* csv = cmd->add_flag("--csv", args->csv, "CSV of the fused frames");
  auto* bvh = cmd->add_flag("--bvh", args->bvh, "BVH motion of the arm and hand");
  auto* xdf = cmd->add_flag("--xdf", args->xdf, "XDF 1.0 for pyxdf, MNE, EEGLAB and LabRecorder's tools");
  auto* tree = cmd->add_option("--tree", args->tree, "With --xdf: add the live matcher's predictions from this move "
                                                     "tree (graspctl tree build)");
  tree->needs(xdf);
  csv->excludes(bvh)->excludes(xdf);
  bvh->excludes(csv)->excludes(xdf);
  xdf->excludes(csv)->excludes(bvh);
  cmd->callback([args] {
    if (!args->csv && !args->bvh && !args->xdf) throw CLI::ValidationError("export", "say --csv, --bvh or --xdf");
    if (args->xdf && args->output == "-") throw CLI::ValidationError("export", "--xdf needs -o FILE.xdf");
    run(clip_export(*args));
  });
}

void add_session_export_command(CLI::App& session) {
  auto dir = std::make_shared<std::string>();
  auto output = std::make_shared<std::string>();
  auto xdf = std::make_shared<bool>(false);
  auto tree = std::make_shared<std::string>();
  auto* cmd = session.add_subcommand("export", "Export a session's recorded clips (those session.json lists) as one "
                                               "file: --xdf (docs/xdf-export.md). A damaged clip is exported "
                                               "without its bad chunks, said on stderr, exit 1");
  cmd->add_option("DIR", *dir, "Session directory")->required();
  cmd->add_option("-o,--output", *output, "Output file")->required();
  cmd->add_flag("--xdf", *xdf, "XDF 1.0: the clips' frames, device samples and markers in six streams")->required();
  cmd->add_option("--tree", *tree, "Add the live matcher's predictions from this move tree (graspctl tree build)");
  cmd->callback([dir, output, tree] { run(session_export(*dir, *output, *tree)); });
}

void add_plot(CLI::App& clip) {
  auto args = std::make_shared<PlotArgs>();
  auto* cmd = clip.add_subcommand("plot", "Draw the convergence factor and wrist speed over time as SVG, with the "
                                          "trial's start/stop interval and the matcher's tag frames marked");
  cmd->add_option("file", args->file, "Clip file")->required();
  cmd->add_option("-o,--output", args->output, "SVG file, - for stdout")->capture_default_str();
  cmd->add_option("--tag-interval", args->tag_interval, "Mark every Nth frame as a tag (the matcher's interval)")
      ->capture_default_str()->check(CLI::PositiveNumber);
  cmd->callback([args] { run(clip_plot(*args)); });
}

}  // namespace

void add_session_export(CLI::App& session) { add_session_export_command(session); }

void add_recorder_commands(CLI::App& app) {
  add_session_commands(app);
  auto* clip = app.add_subcommand("clip", "Recorded clips: list, info, verify, recover, replay, export, plot");
  clip->require_subcommand(1);
  add_list(*clip);
  add_info(*clip);
  add_verify(*clip);
  add_recover(*clip);
  add_clip_replay(*clip);
  add_export(*clip);
  add_plot(*clip);
}

}  // namespace graspd::tools
