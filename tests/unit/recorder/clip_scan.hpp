// Recorder tests: a clip file read and scanned in one call (for tests; it reports a file it cannot read).
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "recorder/clip_reader.hpp"
#include "recorder/file_sink.hpp"

namespace graspd::recorder::testing {

// The clip file at `path`, scanned; a failed check and an empty scan when it cannot be read.
inline ClipScan scan_clip_file(const std::string& path) {
  auto data = read_whole_file(path);
  EXPECT_TRUE(data) << path;
  return data ? scan_clip(*data) : ClipScan{};
}

}  // namespace graspd::recorder::testing
