// Subject file: fixtures load, every key is required and named in errors, lengths are checked, format round-trips.
#include "core/subject.hpp"
#include "tests/support/read_text.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <sstream>
#include <string>

namespace graspd::core {
namespace {

using graspd::testing::read_text;
const std::string kFixtures = std::string(GRASPD_SOURCE_DIR) + "/tests/fixtures/subjects/";

// The fixture text with the line that starts with `key =` (in any table) removed or replaced.
std::string edit_line(std::string text, const std::string& section, const std::string& key, const std::string& with) {
  const std::size_t sect = text.find("[" + section + "]");
  EXPECT_NE(sect, std::string::npos);
  const std::size_t at = text.find("\n" + key + " ", sect);
  EXPECT_NE(at, std::string::npos) << key;
  const std::size_t end = text.find('\n', at + 1);
  return text.replace(at + 1, end - at - 1, with);
}

TEST(SubjectFile, LoadsTheRightHand22SensorFixture) {
  auto s = load_subject(kFixtures + "S01.toml");
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(s->id, "S01");
  EXPECT_EQ(s->hand, Hand::right);
  EXPECT_DOUBLE_EQ(s->arm.shoulder_m.z, 1.40);
  EXPECT_DOUBLE_EQ(s->arm.upper_arm_m, 0.30);
  EXPECT_EQ(s->exo.channels(), 7u);
  EXPECT_EQ(s->exo.channel_of(ArmAxis::elbow_flexion), 3u);
  EXPECT_DOUBLE_EQ(s->exo.offset[3], 1987.0);
  EXPECT_EQ(s->glove.sensors, 22u);
  EXPECT_EQ(s->glove.fist_raw.size(), 22u);
  EXPECT_DOUBLE_EQ(s->glove.gain_rad[21], 0.0097);
}

TEST(SubjectFile, LoadsTheLeftHand18SensorFixture) {
  auto s = load_subject(kFixtures + "S02.toml");
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(s->hand, Hand::left);
  EXPECT_EQ(s->glove.sensors, 18u);
  EXPECT_EQ(s->exo.channels(), 18u);
  EXPECT_EQ(s->exo.channel_of(ArmAxis::shoulder_flexion), 9u);
}

TEST(SubjectFile, EveryKeyIsRequiredAndTheErrorNamesItAndTheFile) {
  const std::string text = read_text(kFixtures + "S01.toml");
  const std::pair<const char*, const char*> keys[] = {
      {"subject", "id"}, {"subject", "hand"}, {"arm", "shoulder_m"}, {"arm", "upper_arm_m"}, {"arm", "forearm_m"},
      {"arm", "hand_m"}, {"exo", "shoulder_flexion"}, {"exo", "wrist_deviation"}, {"exo", "offset"},
      {"exo", "gain_deg"}, {"glove", "sensors"}, {"glove", "offset"}, {"glove", "gain_rad"}, {"glove", "flat_raw"},
      {"glove", "fist_raw"}};
  for (const auto& [section, key] : keys) {
    auto s = parse_subject(edit_line(text, section, key, "# removed"), "S01.toml");
    ASSERT_FALSE(s.ok()) << key;
    EXPECT_EQ(s.error().message, std::string("S01.toml: ") + section + "." + key + ": missing key");
  }
}

TEST(SubjectFile, AMissingTableIsNamed) {
  auto s = parse_subject("[subject]\nid = \"x\"\nhand = \"right\"\n", "x.toml");
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().message, "x.toml: arm: missing table");
}

TEST(SubjectFile, ArrayLengthsAreCheckedAgainstSensorsAndChannels) {
  const std::string text = read_text(kFixtures + "S01.toml");
  auto short_glove = parse_subject(edit_line(text, "glove", "sensors", "sensors = 18"), "S01.toml");
  ASSERT_FALSE(short_glove.ok());
  EXPECT_EQ(short_glove.error().message, "S01.toml: glove.offset: expected 18 values (glove.sensors), got 22");

  auto gain = parse_subject(edit_line(text, "exo", "gain_deg", "gain_deg = [0.088, 0.088]"), "S01.toml");
  ASSERT_FALSE(gain.ok());
  EXPECT_NE(gain.error().message.find("exo.gain_deg: expected 7 values"), std::string::npos) << gain.error().message;

  auto channel = parse_subject(edit_line(text, "exo", "wrist_deviation", "wrist_deviation = 7"), "S01.toml");
  ASSERT_FALSE(channel.ok());
  EXPECT_NE(channel.error().message.find("exo.wrist_deviation: channel 7 out of range"), std::string::npos);

  auto dup = parse_subject(edit_line(text, "exo", "wrist_deviation", "wrist_deviation = 3"), "S01.toml");
  ASSERT_FALSE(dup.ok());
  EXPECT_NE(dup.error().message.find("already used by exo.elbow_flexion"), std::string::npos);
}

TEST(SubjectFile, BadValuesAreRejectedByKey) {
  const std::string text = read_text(kFixtures + "S01.toml");
  const std::tuple<const char*, const char*, const char*, const char*> cases[] = {
      {"subject", "hand", "hand = \"both\"", "S01.toml: subject.hand: expected \"right\" or \"left\""},
      {"arm", "forearm_m", "forearm_m = -0.25", "S01.toml: arm.forearm_m: expected a length"},
      {"arm", "hand_m", "hand_m = \"long\"", "S01.toml: arm.hand_m: expected a number"},
      {"arm", "shoulder_m", "shoulder_m = [0.0, 1.4]", "S01.toml: arm.shoulder_m: expected 3 values"},
      {"exo", "elbow_flexion", "elbow_flexion = 3.5", "S01.toml: exo.elbow_flexion: expected an integer"},
      {"glove", "sensors", "sensors = 20", "S01.toml: glove.sensors: expected 18 or 22"},
      {"glove", "gain_rad", "gain_rad = [0.01, \"x\"]", "S01.toml: glove.gain_rad[1]: expected a number"},
      {"arm", "hand_m", "hand_m = nan", "S01.toml: arm.hand_m: expected a finite number"},
  };
  for (const auto& [section, key, line, prefix] : cases) {
    auto s = parse_subject(edit_line(text, section, key, line), "S01.toml");
    ASSERT_FALSE(s.ok()) << line;
    EXPECT_EQ(s.error().message.rfind(prefix, 0), 0u) << s.error().message;
  }
}

TEST(SubjectFile, UnknownKeysAreRejectedSoTyposDoNotPass) {
  const std::string text = read_text(kFixtures + "S01.toml");
  auto s = parse_subject(edit_line(text, "arm", "hand_m", "hand_m = 0.19\nhandm = 0.2"), "S01.toml");
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().message, "S01.toml: arm.handm: unknown key");
}

TEST(SubjectFile, SyntaxErrorsGiveFileLineAndColumn) {
  auto s = parse_subject("[subject]\nid = \"S01\nhand = \"right\"\n", "bad.toml");
  ASSERT_FALSE(s.ok());
  EXPECT_TRUE(std::regex_search(s.error().message, std::regex("^bad\\.toml:2:[0-9]+: "))) << s.error().message;
}

TEST(SubjectFile, AMissingFileIsNamed) {
  auto s = load_subject(kFixtures + "no-such-subject.toml");
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("no-such-subject.toml: cannot open"), std::string::npos);
}

void expect_equal(const Subject& a, const Subject& b) {
  EXPECT_EQ(a.id, b.id);
  EXPECT_EQ(a.hand, b.hand);
  EXPECT_EQ(a.arm.shoulder_m, b.arm.shoulder_m);
  EXPECT_EQ(a.arm.upper_arm_m, b.arm.upper_arm_m);
  EXPECT_EQ(a.arm.forearm_m, b.arm.forearm_m);
  EXPECT_EQ(a.arm.hand_m, b.arm.hand_m);
  EXPECT_EQ(a.exo.channel, b.exo.channel);
  EXPECT_EQ(a.exo.offset, b.exo.offset);
  EXPECT_EQ(a.exo.gain_deg, b.exo.gain_deg);
  EXPECT_EQ(a.glove.sensors, b.glove.sensors);
  EXPECT_EQ(a.glove.offset, b.glove.offset);
  EXPECT_EQ(a.glove.gain_rad, b.glove.gain_rad);
  EXPECT_EQ(a.glove.flat_raw, b.glove.flat_raw);
  EXPECT_EQ(a.glove.fist_raw, b.glove.fist_raw);
}

TEST(SubjectFile, FormatThenParseGivesTheSameSubjectBitForBit) {
  for (const char* name : {"S01.toml", "S02.toml"}) {
    auto s = load_subject(kFixtures + name);
    ASSERT_TRUE(s.ok()) << s.error().message;
    Subject odd = *s;
    odd.id = "S \"quoted\" \\ id";
    odd.arm.hand_m = 0.1 + 0.2;          // not exactly representable in short decimal
    odd.glove.gain_rad[0] = 1.0 / 3.0;
    odd.exo.offset[0] = 1e-7;
    for (const Subject& subject : {*s, odd}) {
      const std::string text = format_subject(subject);
      auto back = parse_subject(text, "formatted");
      ASSERT_TRUE(back.ok()) << back.error().message << "\n" << text;
      expect_equal(subject, *back);
      EXPECT_EQ(format_subject(*back), text);
    }
  }
}

TEST(SubjectFile, ValidateRejectsASubjectBuiltInCodeWithShortArrays) {
  auto s = load_subject(kFixtures + "S01.toml");
  ASSERT_TRUE(s.ok());
  Subject bad = *s;
  bad.glove.fist_raw.pop_back();
  auto st = validate_subject(bad);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message.find("glove.fist_raw: expected 22 values"), std::string::npos);
}

TEST(GloveCalibration, AngleIsGainTimesRawMinusOffset) {
  auto s = load_subject(kFixtures + "S01.toml");
  ASSERT_TRUE(s.ok());
  const GloveCalibration& g = s->glove;
  EXPECT_DOUBLE_EQ(glove_angle_rad(g, 4, 171.0), 0.0124 * (171.0 - 58.0));
  std::vector<std::uint16_t> raw(g.fist_raw.begin(), g.fist_raw.end());
  std::vector<double> out(22, -99.0);
  glove_angles_rad(g, std::span<const std::uint16_t>(raw), out);
  for (std::size_t i = 0; i < 22; ++i) EXPECT_DOUBLE_EQ(out[i], g.gain_rad[i] * (g.fist_raw[i] - g.offset[i])) << i;
}

}  // namespace
}  // namespace graspd::core
