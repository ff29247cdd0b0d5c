// daemon::Client (for graspctl): addresses, Hello, request/reply matching, events, and refusals as errors.
#include "daemon/client.hpp"
#include "server_fixture.hpp"

namespace graspd::daemon::testing {
namespace {

namespace v1 = graspd::v1;

TEST_F(ServerFixture, ClientLibraryConnectsByUnixAndTcpAddressAndReadsHello) {
  start();
  auto u = Client::connect("unix:" + config_.unix_listener.path);
  ASSERT_TRUE(u) << u.error().message;
  EXPECT_EQ(u->hello().protocol_version(), protocol::kProtocolVersion);
  EXPECT_TRUE(u->hello().control_allowed());
  auto bare = Client::connect(config_.unix_listener.path);
  ASSERT_TRUE(bare) << bare.error().message;
  auto t = Client::connect("tcp:127.0.0.1:" + std::to_string(server_->tcp_port()));
  ASSERT_TRUE(t) << t.error().message;
  EXPECT_FALSE(t->hello().control_allowed());
}

TEST_F(ServerFixture, ClientLibraryErrorsNameTheAddress) {
  start();
  auto missing = Client::connect("unix:" + dir_ + "/nope.sock");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find(dir_ + "/nope.sock"), std::string::npos) << missing.error().message;
  auto bad = Client::connect("carrier-pigeon:1");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("expected unix:PATH or tcp:HOST:PORT"), std::string::npos);
}

TEST_F(ServerFixture, ClientLibraryMatchesRepliesToRequestsPastEvents) {
  start();
  auto c = Client::connect("unix:" + config_.unix_listener.path);
  ASSERT_TRUE(c) << c.error().message;
  v1::ClientMessage sub;
  sub.mutable_subscribe()->add_streams(v1::STREAM_PREDICTIONS);
  auto r = c->request(sub);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_TRUE(r->has_subscribe_reply());
  ASSERT_TRUE(eventually([&] { return server_->subscriber_count() == 1; }));
  v1::Prediction p;
  p.set_sequence(11);
  server_->publish(p);
  auto event = c->read(2 * core::kNsPerSec);
  ASSERT_TRUE(event) << event.error().message;
  EXPECT_EQ(event->prediction().sequence(), 11u);
  server_->publish(p);  // an event that arrives before the reply is skipped by request()
  v1::ClientMessage status;
  status.mutable_get_status();
  auto s = c->request(status);
  ASSERT_TRUE(s) << s.error().message;
  ASSERT_TRUE(s->has_reply());
  EXPECT_EQ(s->reply().status().clients(), 1u);
}

TEST_F(ServerFixture, ClientLibraryReportsTheServersRefusal) {
  config_.max_clients = 1;
  start();
  auto first = Client::connect("unix:" + config_.unix_listener.path);
  ASSERT_TRUE(first) << first.error().message;
  auto second = Client::connect("unix:" + config_.unix_listener.path);
  ASSERT_FALSE(second);
  EXPECT_NE(second.error().message.find("server.max_clients"), std::string::npos) << second.error().message;
}

TEST_F(ServerFixture, ClientLibraryReadTimesOut) {
  start();
  auto c = Client::connect("unix:" + config_.unix_listener.path);
  ASSERT_TRUE(c);
  auto m = c->read(50 * core::kNsPerMs);
  ASSERT_FALSE(m);
  EXPECT_EQ(m.error().code, ETIMEDOUT);
}

}  // namespace
}  // namespace graspd::daemon::testing
