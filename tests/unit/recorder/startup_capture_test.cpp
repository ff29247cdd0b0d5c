// StartupCapture: each device's latest whole start-up exchange, from its first command after a (re)open or loss
// up to the device going live, both directions; replaced only when a newer one completes; bounded; per device.
#include "recorder/startup_capture.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "tests/unit/recorder/clip_fixtures.hpp"

namespace graspd::recorder {
namespace {

using testing::raw_chunk;
constexpr core::Nanos kMs = core::kNsPerMs;
constexpr auto kGlove = v1::CLIP_DEVICE_CYBERGLOVE;
constexpr auto kExo = v1::CLIP_DEVICE_GYPSY;

v1::RawChunk to(core::Nanos t_ns, const std::string& data, v1::ClipDevice d = kGlove) {
  return raw_chunk(d, v1::RAW_DIRECTION_TO_DEVICE, t_ns, data);
}
v1::RawChunk from(core::Nanos t_ns, const std::string& data, v1::ClipDevice d = kGlove) {
  return raw_chunk(d, v1::RAW_DIRECTION_FROM_DEVICE, t_ns, data);
}

// The CyberGlove's start-up (docs/device-cyberglove.md), abridged: Ctrl-C, ?G, ?S, then S; each answered.
void glove_startup(StartupCapture& c, core::Nanos t0, const std::string& tag = "") {
  c.on_raw(to(t0, "\x03"));
  c.on_raw(to(t0 + 50 * kMs, "?G" + tag));
  c.on_raw(from(t0 + 52 * kMs, "?G\x03"));
  c.on_raw(to(t0 + 60 * kMs, "?S"));
  c.on_raw(from(t0 + 62 * kMs, "?S\x16"));
  c.on_raw(to(t0 + 70 * kMs, "S"));
}

std::vector<std::string> datas(const StartupExchange& ex) {
  std::vector<std::string> out;
  for (const auto& r : ex.chunks) out.push_back(r.data());
  return out;
}

TEST(StartupCapture, KeepsTheWholeExchangeBothDirectionsOnceTheDeviceGoesLive) {
  StartupCapture c;
  c.on_raw(from(0, "leftover record"));  // a glove left streaming: nothing was asked yet
  glove_startup(c, 10 * kMs);
  EXPECT_TRUE(c.in_progress(kGlove));
  EXPECT_FALSE(c.latest(kGlove));  // not complete before the device is live
  c.on_raw(from(82 * kMs, "S\x01\x02"));
  c.on_device_state(kGlove, true, 85 * kMs);
  c.on_raw(from(95 * kMs, "S\x03\x04"));  // streaming: not part of the start-up
  c.on_raw(to(99 * kMs, "\x03"));         // a stopping driver's Ctrl-C while live: not either
  const auto& ex = c.latest(kGlove);
  ASSERT_TRUE(ex);
  EXPECT_EQ(datas(*ex), (std::vector<std::string>{"\x03", "?G", "?G\x03", "?S", "?S\x16", "S", "S\x01\x02"}));
  EXPECT_EQ(ex->chunks[1].direction(), v1::RAW_DIRECTION_TO_DEVICE);
  EXPECT_EQ(ex->chunks[2].direction(), v1::RAW_DIRECTION_FROM_DEVICE);
  EXPECT_EQ(ex->first_ns(), 10 * kMs);
  EXPECT_EQ(ex->live_ns, 85 * kMs);
  EXPECT_EQ(ex->bytes, 1u + 2 + 3 + 2 + 3 + 1 + 3);
  EXPECT_FALSE(ex->truncated());
  EXPECT_FALSE(c.in_progress(kGlove));
  EXPECT_FALSE(c.latest(kExo));
}

TEST(StartupCapture, ANewExchangeReplacesTheOldOnlyWhenItCompletes) {
  StartupCapture c;
  glove_startup(c, 0, "1");
  c.on_device_state(kGlove, true, 100 * kMs);
  c.on_device_state(kGlove, false, 5000 * kMs);  // lost
  glove_startup(c, 5100 * kMs, "2");             // the reconnect, half-way
  ASSERT_TRUE(c.latest(kGlove));
  EXPECT_EQ(c.latest(kGlove)->chunks[1].data(), "?G1");  // a take opened now still gets the whole first one
  c.on_device_state(kGlove, true, 5200 * kMs);
  ASSERT_TRUE(c.latest(kGlove));
  EXPECT_EQ(c.latest(kGlove)->chunks[1].data(), "?G2");
  EXPECT_EQ(c.latest(kGlove)->first_ns(), 5100 * kMs);
}

TEST(StartupCapture, AFailedAttemptIsDiscardedAndTheRetryStartsAfresh) {
  StartupCapture c;
  c.on_raw(to(0, "\x03"));
  c.on_raw(to(50 * kMs, "?G"));                 // no answer: the attempt fails
  c.on_device_state(kGlove, false, 300 * kMs);  // reconnecting
  glove_startup(c, 400 * kMs, "b");
  c.on_device_state(kGlove, true, 500 * kMs);
  ASSERT_TRUE(c.latest(kGlove));
  EXPECT_EQ(c.latest(kGlove)->chunks.size(), 6u);
  EXPECT_EQ(c.latest(kGlove)->first_ns(), 400 * kMs);
  EXPECT_EQ(c.latest(kGlove)->chunks[1].data(), "?Gb");
}

TEST(StartupCapture, IsBoundedAndSaysWhatItDropped) {
  StartupCaptureOptions o;
  o.max_bytes = 1024;
  StartupCapture c(o);
  c.on_raw(to(0, "\x03"));
  const std::string block(100, 'x');
  for (int i = 0; i < 20; ++i) c.on_raw(from((i + 1) * kMs, block));
  c.on_raw(to(30 * kMs, "S"));  // past the cut: dropped too, so what is kept stays a prefix
  c.on_device_state(kGlove, true, 40 * kMs);
  const auto& ex = c.latest(kGlove);
  ASSERT_TRUE(ex);
  EXPECT_TRUE(ex->truncated());
  std::size_t cost = 0;
  for (const auto& r : ex->chunks) cost += r.data().size() + StartupCapture::kChunkCostBytes;
  EXPECT_LE(cost, o.max_bytes);
  EXPECT_EQ(ex->chunks.size(), 1u + 8);  // 17 + 8 × 116 = 945 fits; a ninth block would pass 1024
  EXPECT_EQ(ex->dropped_chunks, 12u + 1);
  EXPECT_EQ(ex->dropped_bytes, 12u * 100 + 1);
  const v1::ClipStartup s = startup_summary(*ex);
  EXPECT_EQ(s.chunks(), 9u);
  EXPECT_EQ(s.dropped_chunks(), 13u);
  EXPECT_EQ(s.live_ns(), 40 * kMs);
}

TEST(StartupCapture, KeepsEachDeviceApart) {
  StartupCapture c;
  glove_startup(c, 0);
  c.on_raw(to(5 * kMs, "go", kExo));
  c.on_raw(from(6 * kMs, "ok", kExo));
  c.on_device_state(kExo, true, 10 * kMs);  // the exoskeleton is live; the glove still handshaking
  ASSERT_TRUE(c.latest(kExo));
  EXPECT_EQ(datas(*c.latest(kExo)), (std::vector<std::string>{"go", "ok"}));
  EXPECT_FALSE(c.latest(kGlove));
  EXPECT_TRUE(c.in_progress(kGlove));
  c.on_device_state(kGlove, true, 100 * kMs);
  ASSERT_TRUE(c.latest(kGlove));
  EXPECT_EQ(c.latest(kGlove)->chunks.size(), 6u);
  c.on_raw(to(1, "x", v1::CLIP_DEVICE_UNSPECIFIED));  // an unnamed device is ignored, not a crash
  c.on_device_state(v1::CLIP_DEVICE_UNSPECIFIED, true, 2);
}

TEST(StartupCapture, ADeviceThatNeverWritesHasNone) {
  StartupCapture c;  // the Gypsy streams without being asked (docs/device-gypsy.md)
  c.on_raw(from(0, "GY\x01", kExo));
  c.on_device_state(kExo, true, 10 * kMs);
  c.on_device_state(kExo, false, 20 * kMs);
  c.on_raw(from(30 * kMs, "GY\x01", kExo));
  c.on_device_state(kExo, true, 40 * kMs);
  EXPECT_FALSE(c.latest(kExo));
  EXPECT_FALSE(c.in_progress(kExo));
}

}  // namespace
}  // namespace graspd::recorder
