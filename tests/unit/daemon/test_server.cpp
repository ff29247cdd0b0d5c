// Server over real Unix and loopback TCP sockets: Hello, subscriptions, malformed input, token, client cap.
#include <sys/stat.h>

#include <fstream>

#include <google/protobuf/util/message_differencer.h>

#include "server_fixture.hpp"

namespace graspd::daemon::testing {
namespace {

namespace v1 = graspd::v1;
using google::protobuf::util::MessageDifferencer;

v1::Prediction prediction(std::uint64_t sequence) {
  v1::Prediction p;
  p.set_t_ns(5'000'000'000 + static_cast<std::int64_t>(sequence) * 8'333'333);
  p.set_sequence(sequence);
  p.mutable_tag()->set_clip("S01-a30-t04");
  p.mutable_tag()->set_frame(static_cast<std::uint32_t>(100 + sequence));
  p.set_zone(v1::ZONE_INSIDE);
  p.set_distance(0.125);
  p.set_cf(0.05);
  p.set_latency_ns(410'000);
  p.set_tree_version("tree-7");
  for (int i = 0; i < 22; ++i) p.mutable_chosen()->add_angles_rad(0.02 * i);
  return p;
}

using ServerTest = ServerFixture;

TEST_F(ServerTest, HelloOnUnixSocketAnnouncesVersionDevicesAndControl) {
  start();
  auto c = unix_client();
  ASSERT_TRUE(c.connected());
  v1::ServerMessage m;
  ASSERT_EQ(c.read(m), ReadStatus::message);
  ASSERT_TRUE(m.has_hello());
  EXPECT_EQ(m.hello().protocol_version(), protocol::kProtocolVersion);
  EXPECT_EQ(m.hello().server_name(), "graspd");
  EXPECT_FALSE(m.hello().server_version().empty());
  EXPECT_EQ(m.hello().max_message_bytes(), 1u << 20);
  EXPECT_TRUE(m.hello().control_allowed());
  ASSERT_EQ(m.hello().devices_size(), 1);
  EXPECT_EQ(m.hello().devices(0).name(), "glove");
  EXPECT_EQ(m.hello().devices(0).path(), "/dev/graspd/cyberglove");
  EXPECT_EQ(m.hello().devices(0).state(), v1::DEVICE_STATE_OFFLINE);
}

TEST_F(ServerTest, HelloOnTcpSaysControlNeedsTheToken) {
  config_.token = "s3cret";
  start();
  auto c = tcp_client();
  ASSERT_TRUE(c.connected());
  v1::ServerMessage m;
  ASSERT_EQ(c.read(m), ReadStatus::message);
  EXPECT_FALSE(m.hello().control_allowed());
  EXPECT_TRUE(m.hello().token_required());
}

TEST_F(ServerTest, HelloOnTcpWithoutATokenSaysNoneIsRequired) {
  start();  // no token configured: no control over TCP at all, so no token to ask for
  auto c = tcp_client();
  ASSERT_TRUE(c.connected());
  v1::ServerMessage m;
  ASSERT_EQ(c.read(m), ReadStatus::message);
  EXPECT_FALSE(m.hello().control_allowed());
  EXPECT_FALSE(m.hello().token_required());
}

TEST_F(ServerTest, UnixSocketGetsTheConfiguredModeAndAStaleFileIsReplaced) {
  config_.unix_listener.mode = 0640;
  start();
  struct stat st {};
  ASSERT_EQ(stat(config_.unix_listener.path.c_str(), &st), 0);
  EXPECT_TRUE(S_ISSOCK(st.st_mode));
  EXPECT_EQ(st.st_mode & 0777, 0640u);
  // A second server on the same path must refuse: someone is listening there.
  RecordingControlHandler h;
  Server second(config_, h, ServerOptions{false});
  auto s = second.start();
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find(config_.unix_listener.path), std::string::npos) << s.error().message;
}

TEST_F(ServerTest, RefusesAPathThatIsNotASocket) {
  { std::ofstream(config_.unix_listener.path) << "not a socket"; }
  RecordingControlHandler h;
  Server s(config_, h, ServerOptions{false});
  auto r = s.start();
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("is not a socket"), std::string::npos) << r.error().message;
}

TEST_F(ServerTest, RefusesANonLoopbackTcpAddressUnlessAllowed) {
  config_.unix_listener.enabled = false;
  config_.tcp_listener.address = "0.0.0.0";
  RecordingControlHandler h;
  Server s(config_, h, ServerOptions{false});
  auto r = s.start();
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("listen.tcp.address"), std::string::npos) << r.error().message;
}

TEST_F(ServerTest, SubscriberReceivesPublishedPredictionsUnchanged) {
  start();
  auto c = connected_unix();
  ASSERT_TRUE(c.send(subscribe({v1::STREAM_PREDICTIONS}, v1::QUEUE_DROP_OLDEST, 16, 42)));
  v1::ServerMessage m;
  ASSERT_EQ(c.read(m), ReadStatus::message);
  ASSERT_TRUE(m.has_subscribe_reply());
  EXPECT_EQ(m.subscribe_reply().request_id(), 42u);
  EXPECT_EQ(m.subscribe_reply().policy(), v1::QUEUE_DROP_OLDEST);
  EXPECT_EQ(m.subscribe_reply().queue_size(), 16u);
  ASSERT_TRUE(eventually([&] { return server_->subscriber_count() == 1; }));
  for (std::uint64_t i = 1; i <= 3; ++i) server_->publish(prediction(i));
  for (std::uint64_t i = 1; i <= 3; ++i) {
    ASSERT_EQ(c.read(m), ReadStatus::message);
    ASSERT_TRUE(m.has_prediction());
    EXPECT_TRUE(MessageDifferencer::Equals(m.prediction(), prediction(i))) << m.prediction().DebugString();
  }
}

TEST_F(ServerTest, ClientsGetOnlyTheStreamsTheyAskedFor) {
  start();
  auto status_only = connected_unix();
  ASSERT_TRUE(status_only.send(subscribe({v1::STREAM_DEVICE_STATUS}, v1::QUEUE_DROP_OLDEST, 16)));
  v1::ServerMessage m;
  ASSERT_EQ(status_only.read(m), ReadStatus::message);
  ASSERT_TRUE(eventually([&] { return server_->subscriber_count() == 1; }));
  server_->publish(prediction(1));
  v1::DeviceStatus st;
  st.set_device("glove");
  st.set_state(v1::DEVICE_STATE_CONNECTED);
  st.set_message("handshake ok");
  server_->publish(st);
  ASSERT_EQ(status_only.read(m), ReadStatus::message);
  ASSERT_TRUE(m.has_device_status()) << m.DebugString();
  EXPECT_EQ(m.device_status().state(), v1::DEVICE_STATE_CONNECTED);
  EXPECT_EQ(status_only.read(m, std::chrono::milliseconds(100)), ReadStatus::timeout) << m.DebugString();
  // A client connecting now sees the device's new state in Hello.
  auto later = unix_client();
  ASSERT_EQ(later.read(m), ReadStatus::message);
  EXPECT_EQ(m.hello().devices(0).state(), v1::DEVICE_STATE_CONNECTED);
}

TEST_F(ServerTest, SubscribeWithAnUnknownStreamIsAnsweredInvalidArgument) {
  start();
  auto c = connected_unix();
  v1::ClientMessage req;
  req.set_request_id(5);
  req.mutable_subscribe()->add_streams(static_cast<v1::Stream>(77));
  ASSERT_TRUE(c.send(req));
  v1::ServerMessage m;
  ASSERT_EQ(c.read(m), ReadStatus::message);
  ASSERT_TRUE(m.has_reply());
  EXPECT_EQ(m.reply().request_id(), 5u);
  EXPECT_EQ(m.reply().error().code(), v1::ERROR_INVALID_ARGUMENT);
  EXPECT_NE(m.reply().error().message().find("subscribe.streams[0]"), std::string::npos);
}

TEST_F(ServerTest, QueueSizeIsCappedByTheServersMaximum) {
  config_.queue.max_size = 100;
  start();
  auto c = connected_unix();
  ASSERT_TRUE(c.send(subscribe({v1::STREAM_PREDICTIONS}, v1::DISCONNECT_WHEN_SLOW, 1'000'000)));
  v1::ServerMessage m;
  ASSERT_EQ(c.read(m), ReadStatus::message);
  EXPECT_EQ(m.subscribe_reply().queue_size(), 100u);
  EXPECT_EQ(m.subscribe_reply().policy(), v1::DISCONNECT_WHEN_SLOW);
}

TEST_F(ServerTest, GetStatusReportsDevicesClientsAndThePipelinesPart) {
  start();
  auto c = connected_unix();
  v1::ClientMessage req;
  req.set_request_id(9);
  req.mutable_get_status();
  ASSERT_TRUE(c.send(req));
  v1::ServerMessage m;
  ASSERT_EQ(c.read(m), ReadStatus::message);
  ASSERT_TRUE(m.has_reply());
  EXPECT_TRUE(m.reply().ok());
  EXPECT_EQ(m.reply().status().clients(), 1u);
  ASSERT_EQ(m.reply().status().devices_size(), 1);
  EXPECT_EQ(m.reply().status().devices(0).device(), "glove");
  EXPECT_EQ(m.reply().status().tree_version(), "test-tree-1");
  EXPECT_TRUE(m.reply().status().pipeline_running());
}

TEST_F(ServerTest, ControlOverTheUnixSocketReachesTheHandler) {
  start();
  auto c = connected_unix();
  v1::ClientMessage req;
  req.set_request_id(3);
  req.mutable_set_object()->set_name("cup");
  ASSERT_TRUE(c.send(req));
  req.set_request_id(4);
  req.mutable_set_object()->clear_name();
  ASSERT_TRUE(c.send(req));
  v1::ServerMessage m;
  ASSERT_EQ(c.read(m), ReadStatus::message);
  EXPECT_EQ(m.reply().request_id(), 3u);
  EXPECT_TRUE(m.reply().ok());
  ASSERT_EQ(c.read(m), ReadStatus::message);
  EXPECT_EQ(m.reply().request_id(), 4u);
  EXPECT_EQ(m.reply().error().code(), v1::ERROR_INVALID_ARGUMENT);
  EXPECT_NE(m.reply().error().message().find("set_object.name: required"), std::string::npos)
      << m.reply().error().message();
  // The empty name is refused before the handler is asked.
  EXPECT_EQ(handler_.names, (std::vector<std::string>{"set_object"}));
}

}  // namespace
}  // namespace graspd::daemon::testing
