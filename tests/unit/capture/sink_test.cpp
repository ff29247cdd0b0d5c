// The capture pipeline's sinks: a sink that does not keep up drops its oldest events and counts them, while the
// publishing thread (a device's) and the other sinks go on; an inline sink is called on the publishing thread;
// drain waits for what was published; each sink gets only the streams it takes.
#include "capture/sink.hpp"

#include <gtest/gtest.h>

#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

namespace graspd::capture {
namespace {

namespace v1 = graspd::v1;

v1::DeviceStatus status(std::uint64_t n) {
  v1::DeviceStatus s;
  s.set_device("glove");
  s.mutable_health()->set_samples(n);
  return s;
}

// Records the samples counts of the statuses it is given; blocks in each callback while held.
class RecordingSink final : public Sink {
 public:
  explicit RecordingSink(std::string name, unsigned streams = kDeviceStatus) : name_(std::move(name)), streams_(streams) {}
  std::string_view name() const override { return name_; }
  unsigned streams() const override { return streams_; }
  void on_device_status(const v1::DeviceStatus& s) override {
    std::unique_lock lock(mu_);
    seen_.push_back(s.health().samples());
    threads_.push_back(std::this_thread::get_id());
    changed_.notify_all();
    changed_.wait(lock, [this] { return !held_; });
  }
  void on_prediction(const v1::Prediction& p) override {
    std::lock_guard lock(mu_);
    predictions_.push_back(p.sequence());
  }
  void hold() {
    std::lock_guard lock(mu_);
    held_ = true;
  }
  void release() {
    std::lock_guard lock(mu_);
    held_ = false;
    changed_.notify_all();
  }
  // Waits until `n` statuses have come (a failed wait shows as a short list, never a hang of the suite).
  std::vector<std::uint64_t> wait_for(std::size_t n) {
    std::unique_lock lock(mu_);
    changed_.wait_for(lock, std::chrono::seconds(10), [&] { return seen_.size() >= n; });
    return seen_;
  }
  std::vector<std::uint64_t> seen() const {
    std::lock_guard lock(mu_);
    return seen_;
  }
  std::vector<std::thread::id> threads() const {
    std::lock_guard lock(mu_);
    return threads_;
  }
  std::vector<std::uint64_t> predictions() const {
    std::lock_guard lock(mu_);
    return predictions_;
  }

 private:
  std::string name_;
  unsigned streams_;
  mutable std::mutex mu_;
  std::condition_variable changed_;
  bool held_ = false;
  std::vector<std::uint64_t> seen_;
  std::vector<std::thread::id> threads_;
  std::vector<std::uint64_t> predictions_;
};

v1::SinkStatus status_of(const SinkSet& sinks, const std::string& name) {
  for (const v1::SinkStatus& s : sinks.status()) {
    if (s.name() == name) return s;
  }
  ADD_FAILURE() << "no sink " << name;
  return {};
}

TEST(Sinks, ASlowSinkDropsItsOldestEventsAndDelaysNeitherThePublisherNorTheOtherSinks) {
  RecordingSink slow("slow"), fast("fast"), inline_sink("inline");
  SinkSet sinks;
  sinks.attach(slow, {true, 4});
  sinks.attach(fast, {true, 1000});
  sinks.attach(inline_sink, {false, 0});
  slow.hold();
  // The slow sink takes event 0 and then blocks until released: the publisher, a device's thread here, must get
  // through all 100 events all the same.
  sinks.publish(status(0));
  ASSERT_EQ(slow.wait_for(1), std::vector<std::uint64_t>{0});
  for (std::uint64_t n = 1; n < 100; ++n) sinks.publish(status(n));
  const std::vector<std::uint64_t> fast_seen = fast.wait_for(100);
  ASSERT_EQ(fast_seen.size(), 100u) << "the fast sink got every event while the slow one was stuck";
  for (std::uint64_t n = 0; n < 100; ++n) EXPECT_EQ(fast_seen[n], n);
  EXPECT_EQ(inline_sink.seen().size(), 100u);
  EXPECT_EQ(slow.seen().size(), 1u) << "still stuck in its first event";
  const v1::SinkStatus stuck = status_of(sinks, "slow");
  EXPECT_TRUE(stuck.queued());
  EXPECT_EQ(stuck.capacity(), 4u);
  EXPECT_EQ(stuck.waiting(), 4u);
  EXPECT_EQ(stuck.dropped(), 95u) << "99 events after the first, 4 kept";
  slow.release();
  sinks.drain();
  // Drop-oldest: what the slow sink still gets is the newest four.
  EXPECT_EQ(slow.seen(), (std::vector<std::uint64_t>{0, 96, 97, 98, 99}));
  const v1::SinkStatus after = status_of(sinks, "slow");
  EXPECT_EQ(after.delivered(), 5u);
  EXPECT_EQ(after.dropped(), 95u);
  EXPECT_EQ(after.waiting(), 0u);
  EXPECT_EQ(status_of(sinks, "fast").dropped(), 0u);
  EXPECT_EQ(status_of(sinks, "inline").delivered(), 100u);
  EXPECT_FALSE(status_of(sinks, "inline").queued());
}

TEST(Sinks, AnInlineSinkRunsOnThePublishingThreadAndAQueuedOneOnItsOwn) {
  RecordingSink queued("queued"), direct("direct");
  SinkSet sinks;
  sinks.attach(queued);
  sinks.attach(direct, {false, 0});
  sinks.publish(status(1));
  sinks.drain();
  ASSERT_EQ(direct.threads().size(), 1u);
  ASSERT_EQ(queued.threads().size(), 1u);
  EXPECT_EQ(direct.threads()[0], std::this_thread::get_id());
  EXPECT_NE(queued.threads()[0], std::this_thread::get_id());
}

TEST(Sinks, EachSinkGetsOnlyTheStreamsItTakes) {
  RecordingSink statuses("statuses", kDeviceStatus), predictions("predictions", kPredictions);
  SinkSet sinks;
  sinks.attach(statuses, {false, 0});
  sinks.attach(predictions, {false, 0});
  EXPECT_TRUE(sinks.wants(kDeviceStatus));
  EXPECT_TRUE(sinks.wants(kPredictions));
  EXPECT_FALSE(sinks.wants(kRecordedFrames)) << "no sink takes recorded frames: the pipeline fuses none";
  v1::Prediction p;
  p.set_sequence(7);
  sinks.publish(p);
  sinks.publish(status(3));
  EXPECT_EQ(statuses.seen(), std::vector<std::uint64_t>{3});
  EXPECT_TRUE(statuses.predictions().empty());
  EXPECT_EQ(predictions.predictions(), std::vector<std::uint64_t>{7});
  EXPECT_TRUE(predictions.seen().empty());
}

TEST(Sinks, ABatchingSinkTakesItsEventsWithoutBeingWokenForEach) {
  RecordingSink batched("batched");
  SinkSet sinks;
  sinks.attach(batched, {true, 64, 5 * core::kNsPerMs});
  for (std::uint64_t n = 0; n < 10; ++n) sinks.publish(status(n));
  const std::vector<std::uint64_t> seen = batched.wait_for(10);
  ASSERT_EQ(seen.size(), 10u) << "taken within its batch period";
  for (std::uint64_t n = 0; n < 10; ++n) EXPECT_EQ(seen[n], n);
  for (std::uint64_t n = 10; n < 13; ++n) sinks.publish(status(n));
  sinks.drain();  // wakes it at once
  EXPECT_EQ(batched.seen().size(), 13u);
}

TEST(Sinks, WhatAStoppedSinkWasStillToGetIsCountedAsDropped) {
  RecordingSink slow("slow");
  SinkSet sinks;
  sinks.attach(slow, {true, 8});
  slow.hold();
  sinks.publish(status(0));
  ASSERT_EQ(slow.wait_for(1).size(), 1u);
  for (std::uint64_t n = 1; n <= 3; ++n) sinks.publish(status(n));
  slow.release();
  sinks.stop();
  const v1::SinkStatus s = status_of(sinks, "slow");
  EXPECT_EQ(s.delivered() + s.dropped(), 4u);
  sinks.publish(status(9));
  EXPECT_EQ(status_of(sinks, "slow").dropped(), s.dropped() + 1) << "after stop nothing is delivered, all is counted";
}

}  // namespace
}  // namespace graspd::capture
