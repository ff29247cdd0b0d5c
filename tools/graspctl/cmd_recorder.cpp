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
  auto* cmd = clip.add_subcommand("export", "Export a clip's fused frames: --csv (one row a frame) or --bvh "
                                            "(an arm-and-hand skeleton for Blender / MotionBuilder). A damaged clip is "
                                            "exported without the frames of its bad chunks, said on stderr, exit 1");
  cmd->add_option("file", args->file, "Clip file")->required();
  cmd->add_option("-o,--output", args->output, "Output file, - for stdout")->capture_default_str();
  auto* csv = cmd->add_flag("--csv", args->csv, "CSV of the fused frames");
  auto* bvh = cmd->add_flag("--bvh", args->bvh, "BVH motion of the arm and hand");
  csv->excludes(bvh);
  bvh->excludes(csv);
  cmd->callback([args] {
    if (!args->csv && !args->bvh) throw CLI::ValidationError("export", "say --csv or --bvh");
    run(clip_export(*args));
  });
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
