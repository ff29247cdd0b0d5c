// Fixtures for the clip replay tests: a subject, glove records and exoskeleton frames made by the codecs' encoders
// (with the same values as samples), the frames the recorder would store, and clips written from them with
// ClipWriter, optionally carrying a glove start-up exchange. Shared by test_clip_replay.cpp and
// test_clip_replay_startup.cpp.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "core/subject.hpp"
#include "fusion/fuser.hpp"
#include "graspd/v1/clip.pb.h"

namespace graspd::recorder::replay_testing {

using core::Nanos;

constexpr Nanos kT0 = 5'000 * core::kNsPerSec;
constexpr int kGloveRecords = 150;  // 1.5 s at 100 Hz
constexpr int kExoFrames = 180;     // 1.5 s at 120 Hz

core::Subject test_subject();
// S01's calibration; the glove's options (sensors 22, timestamp, status) unless bare_glove_options.
v1::ClipHeader header_for(const core::Subject& s, bool bare_glove_options = false);

struct Streams {
  std::vector<std::pair<Nanos, std::vector<std::uint8_t>>> glove_bytes, exo_bytes;  // arrival, bytes
  std::vector<core::GloveSample> glove;                                            // the same, as values
  std::vector<core::ExoSample> exo;
};

// A 22-sensor glove record with ticks and status (all fixtures' format) of these raw values at device tick
// `ticks`, arriving at `arrival`: its bytes in `bytes`, and the sample the driver makes of it.
core::GloveSample glove_record_of(const std::vector<std::uint16_t>& raw, std::uint32_t ticks, Nanos arrival,
                                  std::vector<std::uint8_t>& bytes);

// The fixtures' i-th exoskeleton frame (7 channels on a slow sine, device clock at 120 Hz) arriving at `arrival`:
// its serial bytes in `bytes`, and the sample the driver makes of it.
core::ExoSample exo_frame(int i, Nanos arrival, std::vector<std::uint8_t>& bytes);

// A hand closing and opening and an arm swinging; arrivals 1–3 ms after sampling (deterministic jitter).
Streams make_streams();
// What the recorder stores: the values (not the bytes) fused in arrival order, as `sim dataset` fuses them.
std::vector<fusion::FusedFrame> reference_frames(const core::Subject& subject, const Streams& s);

struct ClipOptions {
  bool with_exo = true;
  int garbage_glove_record = -1;  // this glove record's bytes are garbled before writing (CRC stays good)
  bool with_startup = false;      // the glove's start-up exchange copied after the header (RawChunk.startup)
  bool bare_glove_options = false;  // the header names no glove options (as graspd's and graspctl session's do)
};

constexpr Nanos kStartupNs = kT0 - 3 * core::kNsPerSec;  // the glove started 3 s before the take

// The glove's start-up as a take carries it: commands (U 1 and D 1 among them: status and timestamp on), answers
// (?N: 22 sensors), and two records that streamed before the device was reported live (valid records: a replay
// that decoded them would find frames the take does not hold).
std::vector<v1::RawChunk> startup_chunks();

// The streams and frames as a final clip (recording order), returned as its bytes.
std::vector<std::uint8_t> write_clip(const std::string& dir, const core::Subject& subject,
                                     const std::vector<fusion::FusedFrame>& frames, ClipOptions opt = {});

class ClipReplayTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("clip_replay_test_" + std::to_string(::getpid()) + "_" +
                                                    ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string dir() const { return dir_.string(); }
  std::filesystem::path dir_;
  core::Subject subject_ = test_subject();
};


}  // namespace graspd::recorder::replay_testing
