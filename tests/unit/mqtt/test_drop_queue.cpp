// The publisher's hand-off: bounded, drop-oldest with a count, FIFO, and a close that wakes the consumer.
#include <gtest/gtest.h>

#include <thread>

#include "mqtt/drop_queue.hpp"

namespace graspd::mqtt {
namespace {

using namespace std::chrono_literals;

TEST(DropQueue, KeepsTheNewestAndCountsTheDropped) {
  DropQueue<int> q(3);
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(q.push(i));
  EXPECT_FALSE(q.push(3));
  EXPECT_FALSE(q.push(4));
  EXPECT_EQ(q.size(), 3u);
  EXPECT_EQ(q.dropped(), 2u);
  EXPECT_EQ(q.pushed(), 5u);
  EXPECT_EQ(q.pop(0ms), 2);
  EXPECT_EQ(q.pop(0ms), 3);
  EXPECT_EQ(q.pop(0ms), 4);
  EXPECT_FALSE(q.pop(0ms).has_value());
}

TEST(DropQueue, PopWaitsForAPushAndCloseWakesIt) {
  DropQueue<int> q(4);
  std::thread producer([&] {
    std::this_thread::sleep_for(20ms);
    q.push(7);
  });
  EXPECT_EQ(q.pop(2s), 7);
  producer.join();
  std::thread closer([&] {
    std::this_thread::sleep_for(20ms);
    q.close();
  });
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(q.pop(5s).has_value());
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 2s);
  closer.join();
  EXPECT_FALSE(q.push(8));
  EXPECT_EQ(q.size(), 0u);
}

TEST(DropQueue, APushNeverWaitsForTheConsumer) {
  DropQueue<std::string> q(16);
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < 100000; ++i) q.push(std::string(64, 'x'));
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 2s);
  EXPECT_EQ(q.size(), 16u);
  EXPECT_EQ(q.dropped(), 100000u - 16u);
}

}  // namespace
}  // namespace graspd::mqtt
