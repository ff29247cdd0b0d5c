// DeliveryQueue: each policy's bound, the drop count carried by the next event, control frames never dropped.
#include <gtest/gtest.h>

#include "daemon/delivery_queue.hpp"
#include "protocol/framing.hpp"

namespace graspd::daemon {
namespace {

namespace v1 = graspd::v1;

Outgoing prediction(std::uint64_t sequence) {
  auto m = std::make_shared<v1::ServerMessage>();
  m->mutable_prediction()->set_sequence(sequence);
  return make_outgoing(std::move(m), true, protocol::kMaxFrameBytes);
}

Outgoing reply(std::uint64_t id) {
  auto m = std::make_shared<v1::ServerMessage>();
  m->mutable_reply()->set_request_id(id);
  m->mutable_reply()->set_ok(true);
  return make_outgoing(std::move(m), false, protocol::kMaxFrameBytes);
}

v1::ServerMessage parse(const Outgoing& o) {
  protocol::FrameDecoder d;
  d.feed(o.frame->data(), o.frame->size());
  v1::ServerMessage m;
  EXPECT_EQ(d.next(m).status, protocol::DecodeStatus::frame);
  return m;
}

TEST(DeliveryQueue, LatestOnlyKeepsTheNewestAndCountsTheReplaced) {
  DeliveryQueue q(v1::LATEST_ONLY, 50, protocol::kMaxFrameBytes);
  EXPECT_EQ(q.capacity(), 1u);
  for (std::uint64_t i = 1; i <= 5; ++i) q.push_event(prediction(i));
  ASSERT_EQ(q.size(), 1u);
  const auto m = parse(q.pop());
  EXPECT_EQ(m.prediction().sequence(), 5u);
  EXPECT_EQ(m.prediction().dropped_before(), 4u);
  EXPECT_EQ(q.dropped_total(), 4u);
}

TEST(DeliveryQueue, DropOldestKeepsTheLastNAndTheFirstDeliveredCarriesTheCount) {
  DeliveryQueue q(v1::QUEUE_DROP_OLDEST, 3, protocol::kMaxFrameBytes);
  std::vector<DeliveryQueue::Push> results;
  for (std::uint64_t i = 1; i <= 10; ++i) results.push_back(q.push_event(prediction(i)));
  EXPECT_EQ(results[2], DeliveryQueue::Push::queued);
  EXPECT_EQ(results[3], DeliveryQueue::Push::dropped);
  std::vector<std::pair<std::uint64_t, std::uint64_t>> got;
  while (!q.empty()) {
    const auto m = parse(q.pop());
    got.emplace_back(m.prediction().sequence(), m.prediction().dropped_before());
  }
  EXPECT_EQ(got, (std::vector<std::pair<std::uint64_t, std::uint64_t>>{{8, 7}, {9, 0}, {10, 0}}));
}

TEST(DeliveryQueue, DropsAreReportedOnceEvenAcrossPops) {
  DeliveryQueue q(v1::QUEUE_DROP_OLDEST, 2, protocol::kMaxFrameBytes);
  q.push_event(prediction(1));
  q.push_event(prediction(2));
  EXPECT_EQ(parse(q.pop()).prediction().dropped_before(), 0u);  // 1
  q.push_event(prediction(3));
  q.push_event(prediction(4));  // drops 2
  const auto m3 = parse(q.pop());
  EXPECT_EQ(m3.prediction().sequence(), 3u);
  EXPECT_EQ(m3.prediction().dropped_before(), 1u);
  EXPECT_EQ(parse(q.pop()).prediction().dropped_before(), 0u);
}

TEST(DeliveryQueue, DisconnectWhenSlowOverflowsInsteadOfDropping) {
  DeliveryQueue q(v1::DISCONNECT_WHEN_SLOW, 2, protocol::kMaxFrameBytes);
  EXPECT_EQ(q.push_event(prediction(1)), DeliveryQueue::Push::queued);
  EXPECT_EQ(q.push_event(prediction(2)), DeliveryQueue::Push::queued);
  EXPECT_EQ(q.push_event(prediction(3)), DeliveryQueue::Push::overflow);
  EXPECT_EQ(q.size(), 2u);
  EXPECT_EQ(q.dropped_total(), 0u);
}

TEST(DeliveryQueue, ControlFramesAreNeitherCountedNorDropped) {
  DeliveryQueue q(v1::QUEUE_DROP_OLDEST, 1, protocol::kMaxFrameBytes);
  q.push_control(reply(7));
  q.push_event(prediction(1));
  q.push_control(reply(8));
  q.push_event(prediction(2));  // drops prediction 1, not the replies
  std::vector<std::string> order;
  while (!q.empty()) {
    const auto m = parse(q.pop());
    order.push_back(m.has_reply() ? "r" + std::to_string(m.reply().request_id())
                                  : "p" + std::to_string(m.prediction().sequence()));
  }
  EXPECT_EQ(order, (std::vector<std::string>{"r7", "r8", "p2"}));
}

TEST(DeliveryQueue, UnreportedDropsAttachToOtherEventKindsToo) {
  DeliveryQueue q(v1::LATEST_ONLY, 1, protocol::kMaxFrameBytes);
  q.push_event(prediction(1));
  auto m = std::make_shared<v1::ServerMessage>();
  m->mutable_device_status()->set_device("glove");
  q.push_event(make_outgoing(std::move(m), true, protocol::kMaxFrameBytes));
  const auto got = parse(q.pop());
  EXPECT_EQ(got.device_status().device(), "glove");
  EXPECT_EQ(got.device_status().dropped_before(), 1u);
}

TEST(DeliveryQueue, SharedFrameIsNotModifiedForOtherClients) {
  DeliveryQueue a(v1::LATEST_ONLY, 1, protocol::kMaxFrameBytes);
  const auto p1 = prediction(1), p2 = prediction(2);
  const std::string before = *p2.frame;
  a.push_event(p1);
  a.push_event(p2);
  EXPECT_EQ(parse(a.pop()).prediction().dropped_before(), 1u);
  EXPECT_EQ(*p2.frame, before);
}

}  // namespace
}  // namespace graspd::daemon
