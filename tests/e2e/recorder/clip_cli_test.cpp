// graspctl clip list | info | verify | export | plot (their implementations) on clips the recorder wrote.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>

#include "recorder/clip_writer.hpp"
#include "tests/e2e/recorder/e2e_util.hpp"
#include "tests/unit/recorder/clip_fixtures.hpp"

namespace graspd::recorder {
namespace {

using namespace testing;

void write_clip(const std::string& dir, const std::string& name, int frames, bool finish) {
  auto w = ClipWriter::open(PosixFileSystem::instance(), dir, name, make_header(name, 0), 0);
  ASSERT_TRUE(w) << w.error().message;
  ASSERT_TRUE((*w)->append_event(make_event(v1::TRIAL_EVENT_START, 0, "go"), 0));
  for (int i = 0; i < frames; ++i) {
    const core::Nanos t = i * core::kNsPerMs;
    ASSERT_TRUE((*w)->append_raw(make_raw(v1::CLIP_DEVICE_GYPSY, static_cast<std::uint64_t>(i), t), t));
    ASSERT_TRUE((*w)->append_frame(make_frame(static_cast<std::uint64_t>(i), t), t));
  }
  if (finish) {
    ASSERT_TRUE((*w)->finish(v1::CLIP_STATUS_COMPLETE, "", frames * core::kNsPerMs));
  }
}

TEST(ClipCli, VerifyNamesTheOffsetOfTheFirstBadChunk) {
  TempDir dir;
  write_clip(dir.path(), "t01", 50, true);
  const std::string path = dir.file("t01.clip");
  EXPECT_EQ(e2e::verify(path).exit_code, 0);
  auto data = read_whole_file(path);
  ASSERT_TRUE(data);
  std::uint64_t target = 0;
  int frames = 0;
  ChunkReader r(*data);
  while (auto c = r.next()) {
    if (c->type == ChunkType::frame && ++frames == 20) target = c->offset;
  }
  (*data)[target + 12] ^= 0x40;
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data->data()),
                                                                static_cast<std::streamsize>(data->size()));
  const e2e::Run bad = e2e::verify(path);
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.output.find("bad chunk at offset " + std::to_string(target) + " (CRC32C mismatch"),
            std::string::npos)
      << bad.output;
  // The frames after the damage are read on: 19 before it, 30 after.
  EXPECT_NE(bad.output.find("49 frames read: 19 before the first bad chunk, 30 after"), std::string::npos) << bad.output;

  // info describes the clip and exits 1; export writes the 49 good frames and exits 1; recover keeps them all.
  const e2e::Run info = e2e::info(path);
  EXPECT_EQ(info.exit_code, 1) << info.output;
  EXPECT_NE(info.output.find("damaged: bad chunk at offset " + std::to_string(target)), std::string::npos)
      << info.output;
  const e2e::Run csv = e2e::export_clip(path, dir.file("t01.csv"), true, false);
  EXPECT_EQ(csv.exit_code, 1) << csv.output;
  EXPECT_NE(csv.output.find("damaged: bad chunk at offset"), std::string::npos) << csv.output;
  auto rows = read_whole_file(dir.file("t01.csv"));
  ASSERT_TRUE(rows);
  EXPECT_EQ(std::count(rows->begin(), rows->end(), '\n'), 50) << "a header line and the 49 good frames";
  const e2e::Run rec = e2e::recover(path);
  EXPECT_EQ(rec.exit_code, 0) << rec.output;
  EXPECT_NE(rec.output.find("(49 frames)"), std::string::npos) << rec.output;
  EXPECT_EQ(e2e::verify(dir.file("t01.recovered.clip")).exit_code, 0) << "the recovered clip is whole";
}

// A file that is not a clip (here: the clip magic then two bytes, shorter than the preamble) is an error for
// info: it names the file and what byte 0 holds, and gives no recover advice (recover has nothing to work on).
TEST(ClipCli, InfoOnANonClipFailsNamingTheFileAndItsFirstBytes) {
  TempDir dir;
  const std::string tiny = dir.file("tiny.clip");
  std::ofstream(tiny, std::ios::binary).write("GRASPCLP\x01\x00", 10);
  const e2e::Run r = e2e::info(tiny);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find(tiny + ": not a clip: file is 10 bytes, shorter than the 16-byte clip preamble; "
                          "byte 0 holds \"GRASPCLP\\x01\\x00\""), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("recover"), std::string::npos) << r.output;
  const std::string text = dir.file("notes.clip");
  std::ofstream(text) << "trial notes, not a clip at all\n";
  const e2e::Run t = e2e::info(text);
  EXPECT_EQ(t.exit_code, 1) << t.output;
  EXPECT_NE(t.output.find(text + ": not a clip: the file does not start with \"GRASPCLP\"; byte 0 holds "
                          "\"trial notes, not\" ..."), std::string::npos) << t.output;
  EXPECT_EQ(t.output.find("recover"), std::string::npos) << t.output;
}

TEST(ClipCli, ListShowsEachClipWithItsState) {
  TempDir dir;
  write_clip(dir.path(), "t01", 30, true);
  write_clip(dir.path(), "t02", 20, false);
  const e2e::Run list = e2e::list_json(dir.path());
  ASSERT_EQ(list.exit_code, 0) << list.output;
  EXPECT_NE(list.output.find(R"("file":"t01.clip")"), std::string::npos) << list.output;
  EXPECT_NE(list.output.find(R"("state":"complete")"), std::string::npos) << list.output;
  EXPECT_NE(list.output.find(R"("file":"t02.clip.partial")"), std::string::npos) << list.output;
  EXPECT_NE(list.output.find(R"("state":"unfinished")"), std::string::npos) << list.output;
  const e2e::Run verify = e2e::verify(dir.file("t02.clip.partial"));
  EXPECT_EQ(verify.exit_code, 2);
  EXPECT_NE(verify.output.find("no footer"), std::string::npos) << verify.output;
}

TEST(ClipCli, InfoPrintsHeaderCountsAndDuration) {
  TempDir dir;
  write_clip(dir.path(), "t03", 101, true);
  const e2e::Run info = e2e::info(dir.file("t03.clip"));
  ASSERT_EQ(info.exit_code, 0) << info.output;
  for (const char* want : {"state: complete", "trial: t03", "angle_deg: 30  attempt: 4", "frames: 101",
                           "raw: 101 (cyberglove 0, gypsy 101)", "duration_s: 0.100", "event: start"}) {
    EXPECT_NE(info.output.find(want), std::string::npos) << want << "\n" << info.output;
  }
}

TEST(ClipCli, InfoShowsTheStartUpExchangeATakeCarriesPerDevice) {
  TempDir dir;
  v1::ClipHeader h = make_header("t06", 5 * core::kNsPerSec);
  auto w = ClipWriter::open(PosixFileSystem::instance(), dir.path(), "t06", h, h.start_host_ns());
  ASSERT_TRUE(w) << w.error().message;
  for (int i = 0; i < 3; ++i) {  // ?G, its answer, S: 2 s before the take
    v1::RawChunk r = make_raw(v1::CLIP_DEVICE_CYBERGLOVE, static_cast<std::uint64_t>(i), (3000 + i) * core::kNsPerMs);
    r.set_direction(i == 1 ? v1::RAW_DIRECTION_FROM_DEVICE : v1::RAW_DIRECTION_TO_DEVICE);
    r.set_startup(true);
    ASSERT_TRUE((*w)->append_raw(r, h.start_host_ns()));
  }
  for (int i = 0; i < 10; ++i) {
    const core::Nanos t = h.start_host_ns() + i * core::kNsPerMs;
    ASSERT_TRUE((*w)->append_raw(make_raw(v1::CLIP_DEVICE_GYPSY, static_cast<std::uint64_t>(i), t), t));
  }
  ASSERT_TRUE((*w)->finish(v1::CLIP_STATUS_COMPLETE, "", h.start_host_ns() + 100 * core::kNsPerMs));
  const e2e::Run info = e2e::info(dir.file("t06.clip"));
  ASSERT_EQ(info.exit_code, 0) << info.output;
  for (const char* want : {"raw: 13 (cyberglove 3, gypsy 10) incl. 3 start-up copies",
                           "startup: cyberglove 3 chunks (2 host->device", "1 device->host",
                           "host_ns 3000000000..3002000000, 1.998 s before the take", "duration_s: 0.009"}) {  // the take only
    EXPECT_NE(info.output.find(want), std::string::npos) << want << "\n" << info.output;
  }
  EXPECT_EQ(info.output.find("startup: gypsy"), std::string::npos) << info.output;
  const e2e::Run json = e2e::run([&] { return e2e::cli::clip_info(e2e::cli::InfoArgs{dir.file("t06.clip"), true}); });
  EXPECT_NE(json.output.find(R"("chunks_to_device":2)"), std::string::npos) << json.output;
  EXPECT_NE(json.output.find(R"("raw_startup":3)"), std::string::npos) << json.output;
}

TEST(ClipCli, ExportCsvBvhAndPlot) {
  TempDir dir;
  write_clip(dir.path(), "t04", 40, true);
  const e2e::Run csv = e2e::export_clip(dir.file("t04.clip"), "-", true, false);
  ASSERT_EQ(csv.exit_code, 0) << csv.output;
  EXPECT_EQ(std::count(csv.output.begin(), csv.output.end(), '\n'), 41);
  const e2e::Run bvh = e2e::export_clip(dir.file("t04.clip"), dir.file("t04.bvh"), false, true);
  ASSERT_EQ(bvh.exit_code, 0) << bvh.output;
  auto text = read_whole_file(dir.file("t04.bvh"));
  ASSERT_TRUE(text);
  const std::string s(text->begin(), text->end());
  EXPECT_EQ(s.rfind("HIERARCHY\nROOT Shoulder", 0), 0u);
  EXPECT_NE(s.find("Frames: 40"), std::string::npos);
  const e2e::Run plot = e2e::plot(dir.file("t04.clip"));
  ASSERT_EQ(plot.exit_code, 0) << plot.output;
  EXPECT_NE(plot.output.find("<svg"), std::string::npos);
}

TEST(ClipCli, RecoverRefusesACompleteClip) {
  TempDir dir;
  write_clip(dir.path(), "t05", 10, true);
  const e2e::Run r = e2e::recover(dir.file("t05.clip"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("nothing to recover"), std::string::npos) << r.output;
}

// A negative or non-finite object margin makes the header a bad chunk: info, verify, export and recover all
// refuse the clip the same way, naming the file, the header's offset and object_margin_m.
TEST(ClipCli, ANegativeMarginIsRefusedTheSameByEveryClipCommand) {
  TempDir dir;
  v1::ClipHeader h = make_header("t07", 0);
  h.set_object_margin_m(-0.1);
  auto w = ClipWriter::open(PosixFileSystem::instance(), dir.path(), "t07", h, 0);
  ASSERT_TRUE(w) << w.error().message;
  ASSERT_TRUE((*w)->append_frame(make_frame(0, 0), 0));
  ASSERT_TRUE((*w)->finish(v1::CLIP_STATUS_COMPLETE, "", 1));
  const std::string path = dir.file("t07.clip");
  const std::string why = "offset 16: header chunk: object_margin_m is -0.1, not a finite number >= 0";
  const e2e::Run runs[] = {e2e::info(path), e2e::verify(path), e2e::export_clip(path, "-", true, false),
                           e2e::recover(path)};
  for (const e2e::Run& r : runs) {
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_NE(r.output.find(path + ": "), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(why), std::string::npos) << r.output;
  }
}

}  // namespace
}  // namespace graspd::recorder
