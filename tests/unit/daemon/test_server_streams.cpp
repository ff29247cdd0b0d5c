// Streams nobody subscribes to: the server knows, on every delivery thread, which streams have subscribers
// (counted before the SubscribeReply leaves), skips the others before copying or serialising an event, and still
// keeps its device table for Hello and GetStatus.
#include "server_fixture.hpp"

namespace graspd::daemon::testing {
namespace {

namespace v1 = graspd::v1;

class ServerStreams : public ServerFixture {};

// Subscribes a connected client to `streams` and reads the reply.
void subscribe_to(TestClient& c, std::initializer_list<v1::Stream> streams) {
  EXPECT_TRUE(c.send(subscribe(streams, v1::QUEUE_DROP_OLDEST, 16)));
  v1::ServerMessage m;
  EXPECT_EQ(c.read(m), ReadStatus::message);
  EXPECT_TRUE(m.has_subscribe_reply());
}

TEST_F(ServerStreams, EachStreamCountsItsSubscribersOnEveryDeliveryThread) {
  config_.delivery_threads = 2;
  start();
  for (int s = v1::STREAM_PREDICTIONS; s <= v1::STREAM_SESSION_EVENTS; ++s) {
    EXPECT_FALSE(server_->has_subscribers(static_cast<v1::Stream>(s))) << "stream " << s;
  }
  std::vector<TestClient> clients;
  for (int i = 0; i < 40; ++i) clients.push_back(connected_unix());  // past 32, clients go to the second loop
  ASSERT_TRUE(eventually([&] { return server_->client_count() == 40u; }));
  subscribe_to(clients.front(), {v1::STREAM_PREDICTIONS});
  subscribe_to(clients.back(), {v1::STREAM_FUSED_FRAMES});
  EXPECT_TRUE(server_->has_subscribers(v1::STREAM_PREDICTIONS));
  EXPECT_TRUE(server_->has_subscribers(v1::STREAM_FUSED_FRAMES));  // the last client is on the second loop
  EXPECT_FALSE(server_->has_subscribers(v1::STREAM_DEVICE_STATUS));
  EXPECT_FALSE(server_->has_subscribers(v1::STREAM_SESSION_EVENTS));
  clients.pop_back();  // closes the fused-frame subscriber
  EXPECT_TRUE(eventually([&] { return !server_->has_subscribers(v1::STREAM_FUSED_FRAMES); }));
  EXPECT_TRUE(server_->has_subscribers(v1::STREAM_PREDICTIONS));
}

TEST_F(ServerStreams, AnEventPublishedOnceTheSubscribeReplyIsReadReachesTheClient) {
  start();
  for (int round = 0; round < 20; ++round) {
    TestClient c = connected_unix();
    subscribe_to(c, {v1::STREAM_FUSED_FRAMES});
    v1::FusedFrame f;
    f.set_t_ns(1000 + round);
    server_->publish(f);
    v1::ServerMessage m;
    ASSERT_EQ(c.read(m, std::chrono::seconds(2)), ReadStatus::message) << "round " << round;
    ASSERT_TRUE(m.has_fused_frame()) << "round " << round;
    EXPECT_EQ(m.fused_frame().t_ns(), 1000 + round);
  }
}

TEST_F(ServerStreams, DeviceStatusWithNoSubscriberStillReachesHelloAndStatus) {
  start();
  v1::DeviceStatus s;
  s.set_device("glove");
  s.set_kind("cyberglove");
  s.set_state(v1::DEVICE_STATE_CONNECTED);
  s.set_message("handshake ok");
  server_->publish(s);  // nobody subscribes to device status
  auto c = unix_client();
  v1::ServerMessage m;
  ASSERT_EQ(c.read(m), ReadStatus::message);
  ASSERT_TRUE(m.has_hello());
  ASSERT_EQ(m.hello().devices_size(), 1);
  EXPECT_EQ(m.hello().devices(0).state(), v1::DEVICE_STATE_CONNECTED);
  v1::ClientMessage req;
  req.set_request_id(3);
  req.mutable_get_status();
  ASSERT_TRUE(c.send(req));
  ASSERT_EQ(c.read_non_event(m), ReadStatus::message);
  ASSERT_EQ(m.reply().status().devices_size(), 1);
  EXPECT_EQ(m.reply().status().devices(0).message(), "handshake ok");
}

}  // namespace
}  // namespace graspd::daemon::testing
