// Capture text format: parse/format round trips, header keys, malformed captures named by line, raw detection.
#include "drivers/transport/capture.hpp"
#include "tests/support/read_text.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

namespace graspd::drivers::transport {
namespace {

using graspd::testing::read_text;
std::string fixture(const std::string& name) { return std::string(GRASPD_SOURCE_DIR) + "/tests/unit/transport/data/" + name; }

TEST(Capture, ParsesHeaderKeysAndChunksWithLineNumbers) {
  auto cap = parse_capture(read_text(fixture("glove_handshake.cap")));
  ASSERT_TRUE(cap) << cap.error().message;
  EXPECT_EQ(cap->header.version, 1);
  EXPECT_EQ(cap->header.get("device"), "cyberglove");
  EXPECT_EQ(cap->header.get_int("sensors"), 22);
  EXPECT_EQ(cap->header.get("operator"), "alice");  // unknown keys are kept
  EXPECT_EQ(cap->header.get_int("device"), std::nullopt);
  ASSERT_EQ(cap->chunks.size(), 6u);
  EXPECT_EQ(cap->chunks[1].t_ns, 51'200'000);
  EXPECT_EQ(cap->chunks[1].dir, Direction::from_device);
  EXPECT_EQ(cap->chunks[1].bytes, (std::vector<std::uint8_t>{0x03, 0x00}));
  EXPECT_EQ(cap->chunks[0].line, 6);
  EXPECT_EQ(cap->chunks[5].line, 11);
  EXPECT_EQ(cap->device_bytes(), (std::vector<std::uint8_t>{0x03, 0x00, 0x3f, 0x47, 0, 0, 0x47, 0x11, 0x13, 0}));
}

TEST(Capture, FormatThenParseGivesTheSameCapture) {
  auto cap = parse_capture(read_text(fixture("glove_handshake.cap")));
  ASSERT_TRUE(cap);
  std::string text = format_capture_header(cap->header);
  for (const auto& c : cap->chunks) text += format_capture_chunk(c);
  EXPECT_EQ(text, read_text(fixture("glove_handshake.cap")));
  auto again = parse_capture(text);
  ASSERT_TRUE(again);
  ASSERT_EQ(again->chunks.size(), cap->chunks.size());
  for (std::size_t i = 0; i < cap->chunks.size(); ++i) {
    EXPECT_EQ(again->chunks[i].t_ns, cap->chunks[i].t_ns);
    EXPECT_EQ(again->chunks[i].bytes, cap->chunks[i].bytes);
  }
}

TEST(Capture, FormatsMicrosecondsAndLargeTimes) {
  CaptureChunk c{3'600'000'123'456'789, Direction::to_device, {0x00, 0xff}, 0};
  EXPECT_EQ(format_capture_chunk(c), "3600000.123456 > 00 ff\n");
}

TEST(Capture, HeaderSetReplacesOrAppends) {
  CaptureHeader h;
  h.set("device", "gypsy");
  h.set("channels", "7");
  h.set("device", "cyberglove");
  ASSERT_EQ(h.keys.size(), 2u);
  EXPECT_EQ(h.get("device"), "cyberglove");
  EXPECT_EQ(format_capture_header(h), "# graspd-capture 1\n# device: cyberglove\n# channels: 7\n");
}

struct BadCase {
  const char* file;
  const char* expect;  // a fragment of the message
};

class MalformedCapture : public ::testing::TestWithParam<BadCase> {};

TEST_P(MalformedCapture, IsRejectedNamingTheLine) {
  auto cap = parse_capture(read_text(fixture(GetParam().file)));
  ASSERT_FALSE(cap);
  EXPECT_NE(cap.error().message.find(GetParam().expect), std::string::npos) << cap.error().message;
}

INSTANTIATE_TEST_SUITE_P(Files, MalformedCapture,
                         ::testing::Values(BadCase{"bad_direction.cap", "line 4: direction"},
                                           BadCase{"bad_hex.cap", "line 3: bad hex byte"},
                                           BadCase{"time_backwards.cap", "line 4: time goes backwards"}));

TEST(Capture, RejectsMalformedLinesInline) {
  EXPECT_NE(parse_capture("# graspd-capture 2\n").error().message.find("line 1: unsupported capture version 2"),
            std::string::npos);
  EXPECT_NE(parse_capture("hello\n").error().message.find("line 1: not a capture"), std::string::npos);
  EXPECT_NE(parse_capture("# graspd-capture 1\n0.5 <\n").error().message.find("line 2: chunk has no bytes"),
            std::string::npos);
  EXPECT_NE(parse_capture("# graspd-capture 1\n\nabc > 01\n").error().message.find("line 3: bad time"),
            std::string::npos);
  EXPECT_NE(parse_capture("# graspd-capture 1\n0.1 > 011\n").error().message.find("line 2: bad hex"),
            std::string::npos);
  EXPECT_FALSE(parse_capture(""));
}

TEST(Capture, AcceptsCrLfAndBlankLines) {
  auto cap = parse_capture("# graspd-capture 1\r\n# device: gypsy\r\n\r\n0.000001 < AB cd\r\n");
  ASSERT_TRUE(cap) << cap.error().message;
  ASSERT_EQ(cap->chunks.size(), 1u);
  EXPECT_EQ(cap->chunks[0].t_ns, 1000);
  EXPECT_EQ(cap->chunks[0].bytes, (std::vector<std::uint8_t>{0xab, 0xcd}));
  EXPECT_EQ(cap->header.get("device"), "gypsy");
}

TEST(Capture, TellsCapturesFromRawBytes) {
  const std::string head = "# graspd-capture 1\n";
  EXPECT_TRUE(looks_like_capture({reinterpret_cast<const std::uint8_t*>(head.data()), head.size()}));
  const std::uint8_t raw[] = {0x47, 0x00, 0x23, 0x20};
  EXPECT_FALSE(looks_like_capture(raw));
}

TEST(Capture, LoadsRawFilesAsOneDeviceChunk) {
  const std::string path = ::testing::TempDir() + "/raw_bytes.bin";
  const std::vector<std::uint8_t> bytes = {0x47, 0x00, 0x11, 0x13, 0x0a, 0x0d, 0xff};
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  auto cap = load_capture_or_raw(path);
  ASSERT_TRUE(cap) << cap.error().message;
  EXPECT_EQ(cap->device_bytes(), bytes);
  auto missing = load_capture_or_raw("/nonexistent/x.cap");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("/nonexistent/x.cap"), std::string::npos);
}

TEST(Capture, LoadErrorsNameThePathAndLine) {
  auto cap = load_capture_or_raw(fixture("bad_hex.cap"));
  ASSERT_FALSE(cap);
  EXPECT_NE(cap.error().message.find("bad_hex.cap: capture line 3"), std::string::npos) << cap.error().message;
}

}  // namespace
}  // namespace graspd::drivers::transport
