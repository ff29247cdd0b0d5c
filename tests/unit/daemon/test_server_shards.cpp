// Delivery shards (server.delivery_threads): clients past the first few are spread over several event loops;
// each still gets every event in order, control and status work from any shard, and closing clients on any shard
// is counted against the client cap.
#include "server_fixture.hpp"

namespace graspd::daemon::testing {
namespace {

namespace v1 = graspd::v1;

constexpr int kClients = 100;
constexpr std::uint64_t kEvents = 150;

v1::Prediction prediction(std::uint64_t sequence) {
  v1::Prediction p;
  p.set_sequence(sequence);
  p.mutable_tag()->set_clip("S01-a00-t01");
  for (int i = 0; i < 22; ++i) p.mutable_blended()->add_angles_rad(0.01 * i);
  return p;
}

// Reads predictions on every client until each has `want` or the deadline; false on a closed socket.
bool read_predictions(std::vector<TestClient>& clients, std::vector<std::uint64_t>& last, std::uint64_t want,
                      std::vector<bool>& in_order) {
  return read_predictions_until(
      clients, std::chrono::seconds(20),
      [&](std::size_t i, const v1::Prediction& p) {
        in_order[i] = in_order[i] && p.sequence() == last[i] + 1;
        last[i] = p.sequence();
      },
      [&] { return std::all_of(last.begin(), last.end(), [&](std::uint64_t l) { return l == want; }); });
}

class ServerShards : public ServerFixture {};

TEST_F(ServerShards, ClientsOnEveryDeliveryThreadGetEveryEventInOrder) {
  config_.delivery_threads = 3;
  start();
  ASSERT_EQ(server_->delivery_threads(), 3u);
  std::vector<TestClient> clients;
  ASSERT_NO_FATAL_FAILURE(add_prediction_subscribers(clients, kClients, v1::QUEUE_DROP_OLDEST, 1024));
  ASSERT_TRUE(eventually([&] { return server_->subscriber_count() == static_cast<std::size_t>(kClients); }))
      << server_->subscriber_count() << " subscribers counted";
  for (std::uint64_t s = 1; s <= kEvents; ++s) server_->publish(prediction(s));
  std::vector<std::uint64_t> last(kClients, 0);
  std::vector<bool> in_order(kClients, true);
  ASSERT_TRUE(read_predictions(clients, last, kEvents, in_order));
  for (int i = 0; i < kClients; ++i) EXPECT_TRUE(in_order[static_cast<std::size_t>(i)]) << "client " << i;
}

TEST_F(ServerShards, ControlAndStatusWorkFromTheLastShardAndClosingFreesTheCap) {
  config_.delivery_threads = 2;
  config_.max_clients = 60;
  start();
  std::vector<TestClient> clients;
  for (int i = 0; i < 60; ++i) clients.push_back(connected_unix());
  ASSERT_TRUE(eventually([&] { return server_->client_count() == 60u; }));
  // The last client to connect is on the second shard (the first 32 stay on the server's loop).
  v1::ClientMessage req;
  req.set_request_id(7);
  req.mutable_get_status();
  ASSERT_TRUE(clients.back().send(req));
  v1::ServerMessage m;
  ASSERT_EQ(clients.back().read_non_event(m), ReadStatus::message);
  ASSERT_TRUE(m.has_reply());
  EXPECT_EQ(m.reply().request_id(), 7u);
  EXPECT_EQ(m.reply().status().clients(), 60u);
  EXPECT_EQ(m.reply().status().tree_version(), "test-tree-1");
  req.set_request_id(8);
  req.mutable_set_object()->set_name("cup");
  ASSERT_TRUE(clients.back().send(req));
  ASSERT_EQ(clients.back().read_non_event(m), ReadStatus::message);
  EXPECT_TRUE(m.reply().ok());
  // One over the cap is refused; closing clients from both shards frees their places.
  auto refused = unix_client();
  ASSERT_EQ(refused.read(m), ReadStatus::message);
  EXPECT_EQ(m.error().code(), v1::ERROR_TOO_MANY_CLIENTS);
  clients.clear();
  ASSERT_TRUE(eventually([&] { return server_->client_count() == 0u; })) << server_->client_count() << " left";
  auto again = connected_unix();
  EXPECT_TRUE(again.connected());
}

}  // namespace
}  // namespace graspd::daemon::testing
