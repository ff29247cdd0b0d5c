// The `graspctl clip ...` commands, one function each; cmd_recorder.cpp wires them into CLI11.
// Each returns the process exit code after printing what it found; errors name the file and the offset.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "recorder/clip_reader.hpp"

namespace CLI {
class App;
}

namespace graspd::tools {
void add_session_commands(CLI::App& app);  // graspctl session ... (cmd_session.cpp)
void add_clip_replay(CLI::App& clip);      // graspctl clip replay (recorder_replay.cpp)
void add_session_export(CLI::App& session);  // graspctl session export (cmd_recorder.cpp)
}  // namespace graspd::tools

namespace graspd::tools::recorder_cli {

struct ListArgs {
  std::string dir = ".";
  bool json = false;
};
struct InfoArgs {
  std::string file;
  bool json = false;
};
struct VerifyArgs {
  std::vector<std::string> files;
  bool quiet = false;
};
struct RecoverArgs {
  std::string file;
  std::optional<std::string> output;
  bool keep_partial = false;
};
struct ExportArgs {
  std::string file;
  std::string output = "-";
  bool csv = false;
  bool bvh = false;
  bool xdf = false;
  std::string tree{};  // --xdf --tree: add the live matcher's predictions from this move tree
};
struct PlotArgs {
  std::string file;
  std::string output = "-";
  int tag_interval = 10;
};

int clip_list(const ListArgs& args);
int clip_info(const InfoArgs& args);
int clip_verify(const VerifyArgs& args);    // 0 all good and final, 1 a bad chunk, 2 unfinished (no footer)
int clip_recover(const RecoverArgs& args);
// A clip's scan and its fused frames, for the commands that use the frames (export, plot). Prints the error and
// returns nullopt when the file has no readable header; warns when it stops at a bad chunk.
struct ClipFrames {
  graspd::recorder::ClipScan scan;
  std::vector<graspd::v1::ClipFrame> frames;
};
std::optional<ClipFrames> load_clip_frames(const std::string& file, const char* command);  // recorder_load.cpp

int clip_export(const ExportArgs& args);    // recorder_export.cpp
// The clips, in the given order, as one XDF file at `output`, with the predictions of the move tree `tree` when it
// is not empty (recorder_export.cpp; session export uses it too).
int export_xdf(const std::vector<std::string>& files, const std::string& output, const char* command,
               const std::string& tree = {});
// graspctl session export --xdf DIR -o FILE: the clips session.json lists, recorded ones only, as one XDF file.
int session_export(const std::string& dir, const std::string& output, const std::string& tree = {});
int clip_plot(const PlotArgs& args);        // recorder_plot.cpp

}  // namespace graspd::tools::recorder_cli
