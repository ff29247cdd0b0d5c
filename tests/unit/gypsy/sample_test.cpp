// The one Gypsy frame → core::ExoSample conversion: channels, flags and gyro carried, device time from the
// frame counter unwrapped across its 16-bit wrap at the nominal rate.
#include "drivers/gypsy/sample.hpp"

#include <gtest/gtest.h>

namespace graspd::drivers::gypsy {
namespace {

Frame frame(std::uint16_t counter, std::uint8_t channels) {
  Frame f;
  f.counter = counter;
  f.flags = 0x13;
  f.channel_count = channels;
  for (std::size_t i = 0; i < f.channels.size(); ++i) f.channels[i] = static_cast<std::uint16_t>(100 + i);
  return f;
}

TEST(ExoSampleConversion, CarriesChannelsFlagsAndGyro) {
  Frame f = frame(7, 18);
  f.gyro_present = true;
  f.gyro_centi_dps = {1, -2, 3};
  FrameClock clock(120);
  const core::ExoSample s = clock.sample(f, 42);
  EXPECT_EQ(s.host_ns, 42);
  EXPECT_EQ(s.counter, 7);
  EXPECT_EQ(s.flags, 0x13);
  EXPECT_EQ(s.channels, 18);
  EXPECT_EQ(s.raw[17], 117);
  EXPECT_EQ(s.raw[18], 0) << "only the frame's channels";
  ASSERT_TRUE(s.gyro);
  EXPECT_EQ((*s.gyro)[1], -2);
  EXPECT_FALSE(clock.sample(frame(8, 18), 43).gyro);
  EXPECT_EQ(clock.sample(frame(9, static_cast<std::uint8_t>(kMaxChannels)), 44).channels, core::kMaxExoChannels);
}

TEST(ExoSampleConversion, DeviceTimeRunsOnAcrossTheCounterWrap) {
  FrameClock clock(100);
  const core::ExoSample a = clock.sample(frame(65535, 4), 0);
  const core::ExoSample b = clock.sample(frame(1, 4), 0);
  EXPECT_EQ(b.device_ns - a.device_ns, 2 * core::kNsPerSec / 100);
}

}  // namespace
}  // namespace graspd::drivers::gypsy
