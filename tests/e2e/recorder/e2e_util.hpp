// Helpers for the recorder's end-to-end tests: run a `graspctl clip ...` command's implementation (the very
// functions graspctl calls, tools/graspctl/recorder_*.cpp, linked into the test) and capture what it prints.
// In-process so these tests do not depend on every other area's graspctl commands building.
#pragma once

#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "tools/graspctl/recorder_commands.hpp"

namespace graspd::recorder::e2e {

struct Run {
  int exit_code = -1;
  std::string output;  // stdout then stderr
};

inline Run run(const std::function<int()>& command) {
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  Run r;
  r.exit_code = command();
  r.output = ::testing::internal::GetCapturedStdout();
  r.output += ::testing::internal::GetCapturedStderr();
  return r;
}

namespace cli = graspd::tools::recorder_cli;

inline Run verify(const std::string& file) {
  return run([&] { return cli::clip_verify(cli::VerifyArgs{{file}, false}); });
}
inline Run recover(const std::string& file) {
  return run([&] { return cli::clip_recover(cli::RecoverArgs{file, std::nullopt, false}); });
}
inline Run list_json(const std::string& dir) { return run([&] { return cli::clip_list(cli::ListArgs{dir, true}); }); }
inline Run info(const std::string& file) { return run([&] { return cli::clip_info(cli::InfoArgs{file, false}); }); }
inline Run export_clip(const std::string& file, const std::string& out, bool csv, bool bvh) {
  return run([&] { return cli::clip_export(cli::ExportArgs{file, out, csv, bvh}); });
}
inline Run plot(const std::string& file) { return run([&] { return cli::clip_plot(cli::PlotArgs{file, "-", 10}); }); }

}  // namespace graspd::recorder::e2e
