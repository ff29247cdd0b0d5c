// The one FusedFrame ↔ ClipFrame conversion (recorder/clip_frame.hpp), and the storage record's size against the
// clients' graspd.v1.FusedFrame for one typical 22-sensor frame (the figures in recorder/CLIP_FORMAT.md).
#include "recorder/clip_frame.hpp"

#include <gtest/gtest.h>

#include <cstdio>

#include "graspd/v1/graspd.pb.h"

namespace graspd::recorder {
namespace {

// A mid-reach frame: every position, angle and cf a full-precision value, t_ns a few hours of CLOCK_MONOTONIC.
fusion::FusedFrame typical_frame() {
  fusion::FusedFrame f;
  f.t_ns = 22'713'181'087'233;
  f.arrival_ns = f.t_ns + 2'345'678;
  f.shoulder = {0.0123456789, -0.0234567891, 1.4012345678};
  f.elbow = {0.1345678912, -0.2456789123, 1.1567891234};
  f.wrist = {0.2678912345, -0.3789123456, 1.0891234567};
  for (std::size_t i = 0; i < f.fingertips.size(); ++i) {
    const double k = static_cast<double>(i) * 0.0131;
    f.fingertips[i] = {0.3012345678 + k, -0.4123456789 - k, 1.0234567891 + k};
  }
  for (std::size_t i = 0; i < f.palm.size(); ++i) {
    const double k = static_cast<double>(i) * 0.0217;
    f.palm[i] = {0.2812345678 + k, -0.3923456789 - k, 1.0634567891 - k};
  }
  for (std::size_t i = 0; i < 22; ++i) f.hand_rad[i] = 0.0123456789 * static_cast<double>(i + 1);
  f.cf = 0.4234567891;
  return f;
}

graspd::v1::Vec3 vec(const core::Vec3& v) {
  graspd::v1::Vec3 out;
  out.set_x(v.x);
  out.set_y(v.y);
  out.set_z(v.z);
  return out;
}

// The same frame as graspd streams it to clients (graspd.proto's FusedFrame), for the size comparison only.
graspd::v1::FusedFrame as_stream_message(const fusion::FusedFrame& f) {
  graspd::v1::FusedFrame m;
  m.set_t_ns(f.t_ns);
  *m.mutable_shoulder() = vec(f.shoulder);
  *m.mutable_elbow() = vec(f.elbow);
  *m.mutable_wrist() = vec(f.wrist);
  for (const auto& p : f.fingertips) *m.add_fingertips() = vec(p);
  for (const auto& p : f.palm) *m.add_palm() = vec(p);
  for (std::size_t i = 0; i < 22; ++i) m.add_hand_rad(f.hand_rad[i]);
  m.set_cf(f.cf);
  return m;
}

void expect_same_vec(const core::Vec3& a, const core::Vec3& b) {
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.y, b.y);
  EXPECT_EQ(a.z, b.z);
}

TEST(ClipFrameConversion, AFrameComesBackAsItWasStored) {
  const fusion::FusedFrame f = typical_frame();
  const v1::ClipFrame c = to_clip_frame(f, 22);
  EXPECT_EQ(c.shoulder_size(), 3);
  EXPECT_EQ(c.fingertips_size(), 15);
  EXPECT_EQ(c.palm_size(), 9);
  EXPECT_EQ(c.hand_rad_size(), 22);
  const fusion::FusedFrame back = from_clip_frame(c);
  EXPECT_EQ(back.t_ns, f.t_ns);
  EXPECT_EQ(back.arrival_ns, f.t_ns);  // not stored
  expect_same_vec(back.shoulder, f.shoulder);
  expect_same_vec(back.elbow, f.elbow);
  expect_same_vec(back.wrist, f.wrist);
  for (std::size_t i = 0; i < f.fingertips.size(); ++i) expect_same_vec(back.fingertips[i], f.fingertips[i]);
  for (std::size_t i = 0; i < f.palm.size(); ++i) expect_same_vec(back.palm[i], f.palm[i]);
  EXPECT_EQ(back.hand_rad, f.hand_rad);
  EXPECT_EQ(back.cf, f.cf);
  EXPECT_FALSE(back.stale);
}

TEST(ClipFrameConversion, An18SensorGloveStoresItsAnglesOnlyAndAShortRecordReadsAsZeros) {
  fusion::FusedFrame f = typical_frame();
  f.stale = true;
  const v1::ClipFrame c = to_clip_frame(f, 18);
  EXPECT_EQ(c.hand_rad_size(), 18);
  const fusion::FusedFrame back = from_clip_frame(c);
  EXPECT_TRUE(back.stale);
  EXPECT_EQ(back.hand_rad[17], f.hand_rad[17]);
  EXPECT_EQ(back.hand_rad[18], 0.0);
  v1::ClipFrame damaged = c;
  damaged.mutable_wrist()->Truncate(2);  // a record a damaged writer left short: no crash, the point is 0
  damaged.mutable_palm()->Truncate(7);
  const fusion::FusedFrame d = from_clip_frame(damaged);
  expect_same_vec(d.wrist, {});
  expect_same_vec(d.palm[1], f.palm[1]);
  expect_same_vec(d.palm[2], {});
}

TEST(ClipFrameConversion, TheStorageRecordIsSmallerThanTheStreamMessage) {
  const fusion::FusedFrame f = typical_frame();
  const std::size_t clip_bytes = to_clip_frame(f, 22).ByteSizeLong();
  const std::size_t stream_bytes = as_stream_message(f).ByteSizeLong();
  std::printf("one 22-sensor frame: graspd.v1.ClipFrame %zu bytes, graspd.v1.FusedFrame %zu bytes (%.1f %%)\n",
              clip_bytes, stream_bytes, 100.0 * static_cast<double>(clip_bytes) / static_cast<double>(stream_bytes));
  RecordProperty("clip_frame_bytes", static_cast<int>(clip_bytes));
  RecordProperty("fused_frame_bytes", static_cast<int>(stream_bytes));
  // Packed flat doubles: 8 bytes a value plus one tag and length per field, against a tag, a length and three
  // tagged doubles per point in the stream message.
  EXPECT_LT(clip_bytes, stream_bytes);
  EXPECT_EQ(clip_bytes, 1 + 7 + 3 * (2 + 24) + (2 + 120) + (2 + 72) + (3 + 176) + 9);  // t, arm, tips, palm, hand, cf
}

}  // namespace
}  // namespace graspd::recorder
