// The object's grasp margin in what the recorder writes: the clip header (field 17; a clip written before it reads
// as margin 0), the session manifest (optional key "object_margin_m"), and a guided session from plan to clip
// header, manifest, status and resume.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "recorder/clip_reader.hpp"
#include "recorder/clip_writer.hpp"
#include "recorder/session.hpp"
#include "recorder/session_manifest.hpp"
#include "tests/support/fixture_subject.hpp"
#include "tests/unit/recorder/clip_fixtures.hpp"
#include "tests/unit/recorder/clip_scan.hpp"

namespace graspd::recorder {
namespace {

using namespace testing;
constexpr core::Nanos kMs = core::kNsPerMs;

TEST(ClipHeaderMargin, AClipWrittenBeforeMarginsReadsAsNoMargin) {
  // The fuzz corpus's complete clip was written before the field existed (and is not regenerated).
  const ClipScan scan = scan_clip_file(std::string(GRASPD_SOURCE_DIR) + "/tests/fuzz/clip/corpus/complete.clip");
  ASSERT_TRUE(scan.complete()) << (scan.first_bad ? scan.first_bad->reason : "");
  ASSERT_TRUE(scan.header);
  EXPECT_EQ(scan.header->object_size_m_size(), 3);
  EXPECT_EQ(scan.header->object_margin_m(), 0.0);
}

TEST(ClipHeaderMargin, AMarginRoundTripsThroughAWrittenClipAndZeroAddsNoBytes) {
  TempDir dir;
  v1::ClipHeader h = make_header("margin", 1000);
  const std::string without = h.SerializeAsString();
  h.set_object_margin_m(0.0);
  EXPECT_EQ(h.SerializeAsString(), without) << "margin 0 is the old header, byte for byte";
  h.set_object_margin_m(0.10);
  auto w = ClipWriter::open(PosixFileSystem::instance(), dir.path(), "margin", h, 1000);
  ASSERT_TRUE(w) << w.error().message;
  ASSERT_TRUE((*w)->finish(v1::CLIP_STATUS_COMPLETE, "", 2000));
  const ClipScan scan = scan_clip_file(dir.file("margin.clip"));
  ASSERT_TRUE(scan.complete());
  EXPECT_EQ(scan.header->object_margin_m(), 0.10);
  EXPECT_EQ(scan.header->object_name(), "cup");
}

SessionManifest manifest_with(double margin_m) {
  SessionManifest m;
  m.session_id = "S01-handle";
  m.subject_id = "S01";
  m.object_name = "handle";
  m.object_margin_m = margin_m;
  m.upsert({"S01-a00-t01", "S01-a00-t01.clip", 0.0, 1, "complete", 10, 100, ""});
  return m;
}

TEST(ManifestMargin, RoundTripsAndAManifestWithoutItReadsAsZero) {
  auto back = parse_manifest(format_manifest(manifest_with(0.10)));
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->object_margin_m, 0.10);
  auto old = parse_manifest(R"({"format":"graspd-session 1","session_id":"s","subject_id":"S01",
                                "object_name":"cup","trials":[]})");
  ASSERT_TRUE(old) << old.error().message;
  EXPECT_EQ(old->object_margin_m, 0.0);
}

TEST(ManifestMargin, ANegativeOrNonNumericMarginIsAnErrorNamingTheKey) {
  auto negative = parse_manifest(R"({"format":"graspd-session 1","session_id":"s","subject_id":"S01",
                                     "object_name":"cup","object_margin_m":-0.1,"trials":[]})");
  ASSERT_FALSE(negative);
  EXPECT_NE(negative.error().message.find("key \"object_margin_m\" is -0.1"), std::string::npos)
      << negative.error().message;
  auto text = parse_manifest(R"({"format":"graspd-session 1","session_id":"s","subject_id":"S01",
                                 "object_name":"cup","object_margin_m":"wide","trials":[]})");
  ASSERT_FALSE(text);
  EXPECT_NE(text.error().message.find("key \"object_margin_m\" has the wrong type"), std::string::npos)
      << text.error().message;
}

SessionPlan handle_plan(double margin_m) {
  SessionPlan plan;
  plan.subject = graspd::testing::load_fixture_subject("S01.toml");
  plan.object = {"handle", {0.45, 0.0, 0.95}, {0.025, 0.025, 0.15}, margin_m};
  plan.session_id = "S01-handle-test";
  plan.angles_deg = {0};
  plan.attempts = 2;
  return plan;
}

TEST(SessionMargin, ThePlansMarginGoesIntoEveryClipHeaderTheManifestAndTheStatusAndBackOnResume) {
  TempDir tmp;
  const std::string dir = tmp.file("session");
  {
    SessionRecorder rec(PosixFileSystem::instance(), [](const v1::SessionEvent&) {});
    ASSERT_TRUE(rec.start(handle_plan(0.10), dir, 0));
    EXPECT_EQ(rec.status().object_margin_m(), 0.10);
    ASSERT_TRUE(rec.start_trial(10 * kMs));
    rec.on_raw(raw_chunk(v1::CLIP_DEVICE_CYBERGLOVE, v1::RAW_DIRECTION_FROM_DEVICE, 20 * kMs, "S"), 20 * kMs);
    ASSERT_TRUE(rec.stop_trial(100 * kMs));
    ASSERT_TRUE(rec.suspend(200 * kMs));
  }
  const ClipScan clip = scan_clip_file(dir + "/S01-a00-t01.clip");
  ASSERT_TRUE(clip.header);
  EXPECT_EQ(clip.header->object_margin_m(), 0.10);
  auto m = load_manifest(dir);
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_EQ(m->object_margin_m, 0.10);
  SessionRecorder again(PosixFileSystem::instance(), [](const v1::SessionEvent&) {});
  ASSERT_TRUE(again.resume(dir, 300 * kMs));
  EXPECT_EQ(again.status().object_margin_m(), 0.10);
}

TEST(SessionMargin, ANegativeOrNonFiniteMarginFailsThePlanNamingIt) {
  for (double bad : {-0.01, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    auto st = validate_plan(handle_plan(bad));
    ASSERT_FALSE(st) << bad;
    EXPECT_NE(st.error().message.find("object margin"), std::string::npos) << st.error().message;
  }
  EXPECT_TRUE(validate_plan(handle_plan(0.0)));
}

}  // namespace
}  // namespace graspd::recorder
