// The one CyberGlove record → core::GloveSample conversion: values kept up to the core's 22 sensors, status and
// ticks carried, device time from the ticks or, on a hi-res stream, from the time code.
#include "drivers/cyberglove/sample.hpp"

#include <gtest/gtest.h>

#include <string>

namespace graspd::drivers::cyberglove {
namespace {

Record record(std::uint8_t count) {
  Record r;
  r.count = count;
  for (std::size_t i = 0; i < r.raw.size(); ++i) r.raw[i] = static_cast<std::uint16_t>(10 + i);
  return r;
}

TEST(GloveSampleConversion, KeepsAtMostTheCoresSensorCount) {
  const core::GloveSample s = to_core_sample(record(static_cast<std::uint8_t>(kMaxSensors)), 5, std::nullopt);
  EXPECT_EQ(s.sensors, core::kMaxGloveSensors);
  EXPECT_EQ(s.raw[core::kMaxGloveSensors - 1], 10 + core::kMaxGloveSensors - 1);
  EXPECT_EQ(s.host_ns, 5);
  EXPECT_FALSE(s.device_ns);
  EXPECT_EQ(to_core_sample(record(18), 0, std::nullopt).sensors, 18);
}

TEST(GloveSampleConversion, CarriesStatusAndTicks) {
  Record r = record(22);
  r.ticks = 115'200;
  r.status = GloveStatus{true, false, false};
  r.status_byte = 0x21;
  RecordClock clock;
  const core::GloveSample s = clock.sample(r, 7);
  ASSERT_TRUE(s.status && s.ticks && s.device_ns);
  EXPECT_EQ(*s.status, 0x21);
  EXPECT_EQ(*s.ticks, 115'200u);
  r.ticks = 2 * 115'200;
  EXPECT_EQ(*clock.sample(r, 8).device_ns - *s.device_ns, core::kNsPerSec) << "one second of 115200 Hz ticks";
}

TEST(GloveSampleConversion, HiresRecordsWithoutTicksTakeTheTimeCode) {
  Record r = record(22);
  const std::string code = "00:00:01:00:0";
  std::copy(code.begin(), code.end(), r.timecode.begin());
  EXPECT_FALSE(RecordClock(false).sample(r, 0).device_ns) << "no ticks and not hi-res: no device time";
  const core::GloveSample s = RecordClock(true, 3).sample(r, 0);
  ASSERT_TRUE(s.device_ns);
  EXPECT_EQ(*s.device_ns, core::kNsPerSec);
}

}  // namespace
}  // namespace graspd::drivers::cyberglove
