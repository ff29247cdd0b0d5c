// `graspctl clip export --xdf` (its implementation, linked in) on bundled clips (data/sessions.tar.gz), every file
// read back with Debian's libxdf, a reader written outside this project: the six streams, their channel counts
// and labels, sample counts in the samples and the footers, time stamps within 1 µs of the clip's own times, the
// fused values, the markers; the predictions of a move tree; a whole session; a damaged clip; and the encoder's own
// rules (variable-length integers, Boundary chunks, refused streams).
#include <gtest/gtest.h>

#include <xdf.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include <unistd.h>

#include "matcher/move_tree.hpp"
#include "matcher/tag_io.hpp"
#include "recorder/clip_reader.hpp"
#include "recorder/clip_xdf.hpp"
#include "recorder/file_sink.hpp"
#include "recorder/xdf_writer.hpp"
#include "tests/e2e/recorder/e2e_util.hpp"

namespace graspd::recorder {
namespace {

namespace fs = std::filesystem;

constexpr double kOneMicrosecond = 1e-6;

const std::vector<std::string> kClips = {"P01/P01-a00-t01", "P01/P01-a30-t02", "P03/P03-a90-t01"};

class XdfExport : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::string(GRASPD_BINARY_DIR) + "/xdf-e2e-" + std::to_string(::getpid());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::string cmd = "tar -xzf " + std::string(GRASPD_SOURCE_DIR) + "/data/sessions.tar.gz -C " + dir_;
    for (const std::string& c : kClips) cmd += " sessions/" + c + ".clip";
    cmd += " sessions/P02 sessions/tags.jsonl";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static std::string clip(const std::string& name) { return dir_ + "/sessions/" + name + ".clip"; }
  static std::string dir_;
};
std::string XdfExport::dir_;

e2e::Run export_xdf(const std::string& clip, const std::string& out) {
  return e2e::run([&] { return e2e::cli::clip_export(e2e::cli::ExportArgs{clip, out, false, false, true, {}}); });
}

const Xdf::Stream* find_stream(const Xdf& x, const std::string& name) {
  for (const Xdf::Stream& s : x.streams) {
    if (s.info.name == name) return &s;
  }
  return nullptr;
}

std::vector<std::string> labels_of(const Xdf::Stream& s) {
  std::vector<std::string> out;
  for (const auto& ch : s.info.channels) out.push_back(ch.count("label") ? ch.at("label") : "");
  return out;
}

// The CSV export's column names for the keypoints, cf and stale: the fused stream's labels are the same words.
std::vector<std::string> csv_columns(const std::string& clip_path, const std::string& csv_path) {
  const e2e::Run r = e2e::export_clip(clip_path, csv_path, true, false);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(csv_path);
  std::string header;
  std::getline(in, header);
  std::vector<std::string> cols;
  std::size_t at = 0;
  while (at <= header.size()) {
    const std::size_t comma = std::min(header.find(',', at), header.size());
    cols.push_back(header.substr(at, comma - at));
    at = comma + 1;
  }
  std::vector<std::string> out;
  for (const std::string& c : cols) {
    if (c != "t_ns" && c.rfind("hand_rad", 0) != 0) out.push_back(c);
  }
  return out;
}

struct ClipTruth {
  ClipScan scan;
  std::vector<v1::ClipFrame> frames;
};

ClipTruth read_clip(const std::string& path) {
  auto data = read_whole_file(path);
  EXPECT_TRUE(data) << path;
  ClipTruth t;
  ScanVisitors visit;
  visit.on_frame = [&](const v1::ClipFrame& f, std::uint64_t) { t.frames.push_back(f); };
  t.scan = scan_clip(*data, visit);
  return t;
}

void expect_times(const std::vector<double>& got, const std::vector<std::int64_t>& want_ns, const std::string& what) {
  ASSERT_EQ(got.size(), want_ns.size()) << what;
  for (std::size_t i = 0; i < got.size(); ++i) {
    ASSERT_NEAR(got[i], static_cast<double>(want_ns[i]) / 1e9, kOneMicrosecond) << what << " sample " << i;
  }
}

void check_clip_file(const std::string& clip_path, const std::string& xdf_path, const std::string& csv_path) {
  const ClipTruth truth = read_clip(clip_path);
  ASSERT_TRUE(truth.scan.header);
  ASSERT_FALSE(truth.frames.empty());
  Xdf x;
  ASSERT_EQ(x.load_xdf(xdf_path), 0) << xdf_path;
  ASSERT_EQ(x.streams.size(), 6u);
  EXPECT_FLOAT_EQ(x.version, 1.0f);

  std::vector<std::int64_t> frame_ns;
  for (const auto& f : truth.frames) frame_ns.push_back(f.t_ns());
  const std::size_t sensors = static_cast<std::size_t>(truth.frames.front().hand_rad_size());

  const Xdf::Stream* fused = find_stream(x, "graspd fused frames");
  ASSERT_NE(fused, nullptr);
  EXPECT_EQ(fused->info.channel_count, 35);
  EXPECT_EQ(fused->info.channel_format, "double64");
  EXPECT_EQ(labels_of(*fused), csv_columns(clip_path, csv_path));
  EXPECT_EQ(fused->info.sample_count, static_cast<int>(truth.frames.size()));
  expect_times(fused->time_stamps, frame_ns, "fused");
  ASSERT_EQ(fused->time_series.size(), 35u);
  for (std::size_t i = 0; i < truth.frames.size(); ++i) {
    const v1::ClipFrame& f = truth.frames[i];
    // libxdf keeps values as float: compared to float precision.
    EXPECT_FLOAT_EQ(fused->time_series[0][i], static_cast<float>(f.shoulder(0))) << i;
    EXPECT_FLOAT_EQ(fused->time_series[8][i], static_cast<float>(f.wrist(2))) << i;
    EXPECT_FLOAT_EQ(fused->time_series[9][i], static_cast<float>(f.fingertips(0))) << i;
    EXPECT_FLOAT_EQ(fused->time_series[32][i], static_cast<float>(f.palm(8))) << i;
    EXPECT_FLOAT_EQ(fused->time_series[33][i], static_cast<float>(f.cf())) << i;
    EXPECT_EQ(fused->time_series[34][i], f.stale() ? 1.0f : 0.0f) << i;
  }
  EXPECT_NEAR(fused->info.first_timestamp, static_cast<double>(frame_ns.front()) / 1e9, kOneMicrosecond);
  EXPECT_NEAR(fused->info.last_timestamp, static_cast<double>(frame_ns.back()) / 1e9, kOneMicrosecond);
  // A clock offset of 0 at the stream's start and end at least (pyxdf's synchronisation applies and moves nothing).
  ASSERT_GE(fused->clock_times.size(), 2u);
  for (double v : fused->clock_values) EXPECT_EQ(v, 0.0);

  const Xdf::Stream* glove = find_stream(x, "graspd glove angles");
  ASSERT_NE(glove, nullptr);
  EXPECT_EQ(glove->info.channel_count, static_cast<int>(sensors));
  const std::vector<std::string> glove_labels = labels_of(*glove);
  ASSERT_EQ(glove_labels.size(), sensors);
  EXPECT_EQ(glove_labels.front(), "thumb_rotation");
  EXPECT_EQ(glove->info.channels.front().at("unit"), "radians");
  EXPECT_EQ(glove->info.sample_count, static_cast<int>(truth.frames.size()));
  expect_times(glove->time_stamps, frame_ns, "glove angles");
  for (std::size_t i = 0; i < truth.frames.size(); ++i) {
    for (std::size_t k = 0; k < sensors; ++k) {
      ASSERT_FLOAT_EQ(glove->time_series[k][i], static_cast<float>(truth.frames[i].hand_rad(static_cast<int>(k))));
    }
  }

  // The devices' own samples: every one at a host time inside the clip's span, counts in range.
  const double first_s = static_cast<double>(truth.scan.index.first_ns()) / 1e9;
  const double last_s = static_cast<double>(truth.scan.index.last_ns()) / 1e9;
  for (const char* name : {"graspd glove raw", "graspd exoskeleton raw", "graspd exoskeleton angles"}) {
    const Xdf::Stream* s = find_stream(x, name);
    ASSERT_NE(s, nullptr) << name;
    EXPECT_GT(s->time_stamps.size(), truth.frames.size() / 2) << name;
    EXPECT_EQ(s->info.sample_count, static_cast<int>(s->time_stamps.size())) << name;
    EXPECT_TRUE(std::is_sorted(s->time_stamps.begin(), s->time_stamps.end())) << name;
    EXPECT_GE(s->time_stamps.front(), first_s - kOneMicrosecond) << name;
    EXPECT_LE(s->time_stamps.back(), last_s + kOneMicrosecond) << name;
  }
  const Xdf::Stream* exo = find_stream(x, "graspd exoskeleton angles");
  const Xdf::Stream* exo_raw = find_stream(x, "graspd exoskeleton raw");
  EXPECT_EQ(exo->info.channel_count, 7);
  EXPECT_EQ(labels_of(*exo).front(), "shoulder_flexion");
  EXPECT_EQ(labels_of(*exo).back(), "wrist_deviation");
  EXPECT_EQ(exo->time_stamps, exo_raw->time_stamps);
  EXPECT_EQ(exo_raw->info.channel_format, "int16");
  for (const auto& row : exo_raw->time_series) {
    for (float v : row) ASSERT_TRUE(v >= 0 && v <= 4095) << v;
  }
  for (const auto& row : exo->time_series) {
    for (float v : row) ASSERT_LE(std::abs(v), 3.5f) << v;  // radians
  }
  const Xdf::Stream* glove_raw = find_stream(x, "graspd glove raw");
  EXPECT_EQ(labels_of(*glove_raw), glove_labels);

  // Markers: one a clip event, "<kind> <trial_id>", at the event's time.
  const Xdf::Stream* markers = find_stream(x, "graspd markers");
  ASSERT_NE(markers, nullptr);
  EXPECT_EQ(markers->info.channel_format, "string");
  std::vector<std::pair<std::string, double>> events;
  const int marker_index = static_cast<int>(markers - x.streams.data());
  for (const auto& e : x.eventMap) {
    if (e.second == marker_index) events.push_back(e.first);
  }
  ASSERT_EQ(events.size(), truth.scan.events.size());
  EXPECT_EQ(markers->info.sample_count, static_cast<int>(truth.scan.events.size()));
  for (std::size_t i = 0; i < events.size(); ++i) {
    const v1::TrialEvent& e = truth.scan.events[i];
    EXPECT_EQ(events[i].first, xdf_marker_text(truth.scan.header->trial_id(), e.kind(), e.text()));
    EXPECT_NEAR(events[i].second, static_cast<double>(e.host_ns()) / 1e9, kOneMicrosecond);
  }
  EXPECT_EQ(events.front().first, "start " + truth.scan.header->trial_id());
  EXPECT_EQ(events.back().first, "stop " + truth.scan.header->trial_id());
}

TEST_F(XdfExport, LibxdfReadsEveryStreamOfBundledClips) {
  for (const std::string& c : kClips) {
    SCOPED_TRACE(c);
    const std::string out = dir_ + "/" + fs::path(c).filename().string() + ".xdf";
    const e2e::Run r = export_xdf(clip(c), out);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_FALSE(fs::exists(out + ".tmp"));
    check_clip_file(clip(c), out, out + ".csv");
  }
}

TEST_F(XdfExport, ADamagedClipIsWrittenWithoutItsBadChunkAndExitsOne) {
  auto data = read_whole_file(clip(kClips[0]));
  ASSERT_TRUE(data);
  (*data)[data->size() / 2] ^= 0x55;
  const std::string damaged = dir_ + "/damaged.clip";
  std::ofstream(damaged, std::ios::binary).write(reinterpret_cast<const char*>(data->data()),
                                                 static_cast<std::streamsize>(data->size()));
  const ClipTruth truth = read_clip(damaged);
  ASSERT_TRUE(truth.scan.first_bad);
  const std::string out = dir_ + "/damaged.xdf";
  const e2e::Run r = export_xdf(damaged, out);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find(damaged + ": offset " + std::to_string(truth.scan.first_bad->offset)), std::string::npos)
      << r.output;
  Xdf x;
  ASSERT_EQ(x.load_xdf(out), 0);
  const Xdf::Stream* fused = find_stream(x, "graspd fused frames");
  ASSERT_NE(fused, nullptr);
  std::vector<std::int64_t> frame_ns;
  for (const auto& f : truth.frames) frame_ns.push_back(f.t_ns());
  expect_times(fused->time_stamps, frame_ns, "fused");
}

TEST_F(XdfExport, NotAClipIsAnErrorNamingTheFileAndNoFileIsWritten) {
  const std::string junk = dir_ + "/junk.clip";
  std::ofstream(junk) << "not a clip at all";
  const std::string out = dir_ + "/junk.xdf";
  const e2e::Run r = export_xdf(junk, out);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find(junk + ": not a readable clip"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
}

// With a move tree (built here from the bundled tags): two more streams, one prediction a non-stale frame at its
// time, zones and cf in range, the chosen tag a "<clip> <frame>" of the tree.
TEST_F(XdfExport, WithATreeThePredictionsAreTwoMoreStreamsAtTheFramesTimes) {
  auto tags = matcher::read_tags_file(dir_ + "/sessions/tags.jsonl");
  ASSERT_TRUE(tags) << tags.error().message;
  auto tree = matcher::MoveTree::build(std::move(*tags));
  ASSERT_TRUE(tree) << tree.error().message;
  const std::string tree_path = dir_ + "/bundled.tree";
  ASSERT_TRUE(tree->save(tree_path));
  const std::string out = dir_ + "/predicted.xdf";
  const e2e::Run r =
      e2e::run([&] { return e2e::cli::clip_export(e2e::cli::ExportArgs{clip(kClips[1]), out, false, false, true, tree_path}); });
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const ClipTruth truth = read_clip(clip(kClips[1]));
  std::vector<std::int64_t> live_ns;
  for (const auto& f : truth.frames) {
    if (!f.stale()) live_ns.push_back(f.t_ns());
  }
  ASSERT_FALSE(live_ns.empty());
  Xdf x;
  ASSERT_EQ(x.load_xdf(out), 0);
  ASSERT_EQ(x.streams.size(), 8u);
  const Xdf::Stream* p = find_stream(x, "graspd predictions");
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(labels_of(*p), (std::vector<std::string>{"zone", "cf", "distance", "fallback"}));
  expect_times(p->time_stamps, live_ns, "predictions");
  EXPECT_EQ(p->info.sample_count, static_cast<int>(live_ns.size()));
  std::set<float> zones(p->time_series[0].begin(), p->time_series[0].end());
  for (float z : zones) EXPECT_TRUE(z == 0.0f || z == 1.0f || z == 2.0f) << z;
  EXPECT_GE(zones.size(), 2u);  // a reach crosses zones
  for (float cf : p->time_series[1]) ASSERT_TRUE(cf >= -1e-6f && cf <= 1.0f + 1e-6f) << cf;  // blended: rounding
  for (float d : p->time_series[2]) ASSERT_GE(d, 0.0f);
  const Xdf::Stream* chosen = find_stream(x, "graspd predicted tags");
  ASSERT_NE(chosen, nullptr);
  const int index = static_cast<int>(chosen - x.streams.data());
  std::size_t n = 0;
  for (const auto& e : x.eventMap) {
    if (e.second != index) continue;
    ASSERT_LT(n, live_ns.size());
    EXPECT_NEAR(e.first.second, static_cast<double>(live_ns[n]) / 1e9, kOneMicrosecond);
    const std::size_t space = e.first.first.rfind(' ');
    ASSERT_NE(space, std::string::npos) << e.first.first;
    EXPECT_EQ(e.first.first.rfind("P0", 0), 0u) << e.first.first;
    EXPECT_NO_THROW((void)std::stol(e.first.first.substr(space + 1))) << e.first.first;
    ++n;
  }
  EXPECT_EQ(n, live_ns.size());

  const e2e::Run missing =
      e2e::run([&] { return e2e::cli::clip_export(e2e::cli::ExportArgs{clip(kClips[1]), out, false, false, true, dir_ + "/no.tree"}); });
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.output.find(dir_ + "/no.tree"), std::string::npos) << missing.output;
}

// A whole session (40 clips) into one file: every recorded clip's frames and events, in time order, each trial's
// start and stop among the markers.
TEST_F(XdfExport, ASessionIsOneFileWithEveryClipsSamplesAndMarkers) {
  const std::string session = dir_ + "/sessions/P02";
  const std::string out = dir_ + "/P02.xdf";
  const e2e::Run r = e2e::run([&] { return e2e::cli::session_export(session, out); });
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::vector<std::int64_t> frame_ns;
  std::size_t events = 0;
  std::vector<std::string> trials;
  for (const auto& entry : fs::directory_iterator(session)) {
    if (entry.path().extension() != ".clip") continue;
    const ClipTruth t = read_clip(entry.path().string());
    ASSERT_TRUE(t.scan.header);
    for (const auto& f : t.frames) frame_ns.push_back(f.t_ns());
    events += t.scan.events.size();
    trials.push_back(t.scan.header->trial_id());
  }
  ASSERT_EQ(trials.size(), 40u);
  std::sort(frame_ns.begin(), frame_ns.end());
  Xdf x;
  ASSERT_EQ(x.load_xdf(out), 0);
  ASSERT_EQ(x.streams.size(), 6u);
  const Xdf::Stream* fused = find_stream(x, "graspd fused frames");
  ASSERT_NE(fused, nullptr);
  expect_times(fused->time_stamps, frame_ns, "session fused");
  EXPECT_EQ(fused->info.sample_count, static_cast<int>(frame_ns.size()));
  const Xdf::Stream* markers = find_stream(x, "graspd markers");
  ASSERT_NE(markers, nullptr);
  EXPECT_EQ(markers->info.sample_count, static_cast<int>(events));
  std::vector<std::string> names;
  for (const auto& e : x.eventMap) names.push_back(e.first.first);
  ASSERT_EQ(names.size(), events);
  for (const std::string& t : trials) {
    EXPECT_EQ(std::count(names.begin(), names.end(), "start " + t), 1) << t;
    EXPECT_EQ(std::count(names.begin(), names.end(), "stop " + t), 1) << t;
  }
}

TEST_F(XdfExport, ASessionWithoutAManifestIsAnErrorNamingIt) {
  const std::string empty = dir_ + "/no-session";
  fs::create_directories(empty);
  const e2e::Run r = e2e::run([&] { return e2e::cli::session_export(empty, dir_ + "/none.xdf"); });
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("session.json"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ + "/none.xdf"));
}

// The encoder on streams made here: a 25 s file has a Boundary chunk at 10 s and 20 s, libxdf reads all of it.
TEST_F(XdfExport, LongStreamsCarryBoundaryChunksAndReadBackWhole) {
  xdf::File file;
  xdf::Stream s;
  s.id = 7;
  s.name = "ramp <&>";
  s.type = "Test";
  s.channels = {{"a", "", ""}, {"b", "volts", ""}};
  for (int i = 0; i < 2500; ++i) {
    s.times_s.push_back(100.0 + i * 0.01);
    s.values.push_back(i);
    s.values.push_back(-i * 0.5);
  }
  file.streams.push_back(s);
  auto bytes = xdf::encode(file);
  ASSERT_TRUE(bytes) << bytes.error().message;
  std::size_t boundaries = 0;
  const std::vector<std::uint8_t> uuid(std::begin(xdf::kBoundaryUuid), std::end(xdf::kBoundaryUuid));
  for (auto it = bytes->begin(); (it = std::search(it, bytes->end(), uuid.begin(), uuid.end())) != bytes->end(); ++it) {
    ++boundaries;
  }
  EXPECT_EQ(boundaries, 2u);
  const std::string out = dir_ + "/ramp.xdf";
  ASSERT_TRUE(xdf::write_file(out, file));
  Xdf x;
  ASSERT_EQ(x.load_xdf(out), 0);
  ASSERT_EQ(x.streams.size(), 1u);
  EXPECT_EQ(x.streams[0].info.name, "ramp <&>");
  EXPECT_EQ(x.streams[0].info.channels[1].at("unit"), "volts");
  ASSERT_EQ(x.streams[0].time_stamps.size(), 2500u);
  EXPECT_EQ(x.streams[0].time_series[0][2499], 2499.0f);
  EXPECT_EQ(x.streams[0].time_series[1][2499], -1249.5f);
  EXPECT_NEAR(x.streams[0].time_stamps[2499], 124.99, 1e-9);
  // Clock offsets at the start and then every 5 s of the stream, and at its end.
  EXPECT_EQ(x.streams[0].clock_times.size(), 6u);
}

TEST(XdfEncoder, VariableLengthIntegersUseTheFewestBytes) {
  std::vector<std::uint8_t> out;
  xdf::put_varlen(out, 0xFF);
  xdf::put_varlen(out, 0x100);
  xdf::put_varlen(out, 0x100000000ull);
  EXPECT_EQ(out, (std::vector<std::uint8_t>{1, 0xFF, 4, 0x00, 0x01, 0x00, 0x00, 8, 0, 0, 0, 0, 1, 0, 0, 0}));
}

TEST(XdfEncoder, RefusesStreamsThatDoNotAddUpNamingTheStreamAndField) {
  xdf::File file;
  xdf::Stream s;
  s.id = 3;
  s.name = "short";
  s.channels = {{"a", "", ""}, {"b", "", ""}};
  s.times_s = {1.0, 2.0};
  s.values = {1, 2, 3};
  file.streams.push_back(s);
  auto r = xdf::encode(file);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().message, "xdf stream 3 (short): values: 3 entries, 2 samples x 2 channels need 4");

  file.streams[0].values = {1, 2, 3, 4};
  file.streams[0].times_s = {2.0, 1.0};
  r = xdf::encode(file);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().message, "xdf stream 3 (short): times_s[1]: 1 is before the sample before it (2)");

  file.streams[0].times_s = {1.0, 2.0};
  file.streams[0].format = xdf::Format::int16;
  file.streams[0].values = {1, 2, 3, 40000};
  r = xdf::encode(file);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().message, "xdf stream 3 (short): values[3] (sample 1, channel b): 40000 is not an int16");

  file.streams[0].values = {1, 2, 3, 4};
  file.streams.push_back(file.streams[0]);
  r = xdf::encode(file);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().message, "xdf stream 3 (short): id: used by an earlier stream");
}

}  // namespace
}  // namespace graspd::recorder
