// The session manifest: JSON round trip, errors that name the key, and an atomic rewrite.
#include "recorder/session_manifest.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <fstream>

#include "tests/unit/recorder/clip_fixtures.hpp"

namespace graspd::recorder {
namespace {

using namespace testing;

SessionManifest sample() {
  SessionManifest m;
  m.session_id = "2026-12-12-S01";
  m.subject_id = "S01";
  m.object_name = "cup";
  m.upsert({"S01-a00-t01", "S01-a00-t01.clip", 0.0, 1, "complete", 3200, 3'200'000'000, ""});
  m.upsert({"S01-a00-t02", "S01-a00-t02.clip", 0.0, 2, "failed", 120, 120'000'000, "disk full"});
  return m;
}

TEST(SessionManifest, RoundTripsThroughJson) {
  const SessionManifest m = sample();
  auto back = parse_manifest(format_manifest(m));
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(format_manifest(*back), format_manifest(m));
  ASSERT_EQ(back->trials.size(), 2u);
  EXPECT_EQ(back->trials[1].status, "failed");
  EXPECT_EQ(back->trials[1].message, "disk full");
}

TEST(SessionManifest, UpsertReplacesByTrialId) {
  SessionManifest m = sample();
  m.upsert({"S01-a00-t02", "S01-a00-t02.clip", 0.0, 2, "complete", 3000, 3'000'000'000, "redone"});
  ASSERT_EQ(m.trials.size(), 2u);
  EXPECT_EQ(m.find("S01-a00-t02")->status, "complete");
}

TEST(SessionManifest, ErrorsNameTheKey) {
  auto r = parse_manifest(R"({"format":"graspd-session 1","session_id":"s","subject_id":"S01","object_name":"cup",
                              "trials":[{"trial_id":"a","clip":"a.clip","angle_deg":0,"attempt":1,"status":"x",
                              "frames":"many","duration_ns":0,"message":""}]})");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("trials[0]: key \"frames\""), std::string::npos) << r.error().message;
  auto missing = parse_manifest(R"({"format":"graspd-session 1"})");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("\"session_id\""), std::string::npos);
  EXPECT_FALSE(parse_manifest("{not json"));
}

TEST(SessionManifest, JsonThatDoesNotParseIsNamedByItsByteOffset) {
  const std::string text = format_manifest(sample());
  const std::string cut = text.substr(0, text.size() / 2);  // a truncated file
  auto r = parse_manifest(cut);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find(fmt::format("at byte offset {} of {}", cut.size(), cut.size())), std::string::npos)
      << r.error().message;
  EXPECT_NE(r.error().message.find("truncated?"), std::string::npos) << r.error().message;
  auto bad = parse_manifest("{\"format\": x}");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("at byte offset 11 of 13"), std::string::npos) << bad.error().message;
  EXPECT_EQ(bad.error().message.find("truncated"), std::string::npos) << bad.error().message;
}

TEST(SessionManifest, SaveThenLoad) {
  TempDir dir;
  ASSERT_TRUE(save_manifest(PosixFileSystem::instance(), dir.path(), sample()));
  auto m = load_manifest(dir.path());
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_EQ(format_manifest(*m), format_manifest(sample()));
  EXPECT_EQ(list_dir(dir.path()), std::vector<std::string>{"session.json"});
}

TEST(SessionManifest, FailedRewriteLeavesTheOldManifestWhole) {
  TempDir dir;
  ASSERT_TRUE(save_manifest(PosixFileSystem::instance(), dir.path(), sample()));
  SessionManifest next = sample();
  next.upsert({"S01-a00-t03", "S01-a00-t03.clip", 0.0, 3, "complete", 1, 1, ""});
  FaultyFileSystem full(100);  // the new manifest does not fit
  const core::Status st = save_manifest(full, dir.path(), next);
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("ENOSPC"), std::string::npos) << st.error().message;
  auto m = load_manifest(dir.path());
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_EQ(m->trials.size(), 2u);
  EXPECT_EQ(list_dir(dir.path()), std::vector<std::string>{"session.json"}) << "no temp file left behind";

  FaultyFileSystem no_rename(1 << 20);
  no_rename.fail_rename = true;
  ASSERT_FALSE(save_manifest(no_rename, dir.path(), next));
  EXPECT_EQ(load_manifest(dir.path())->trials.size(), 2u);
}

}  // namespace
}  // namespace graspd::recorder
