// The batched fan-out (server.io_uring): at a steady rate nearly every client write goes out in an io_uring batch
// of one call per event and delivery thread, byte-exact and in order, on one delivery thread and on two; with
// server.io_uring = false nothing is batched and the clients get the same.
#include "server_fixture.hpp"

namespace graspd::daemon::testing {
namespace {

namespace v1 = graspd::v1;

constexpr int kClients = 50;
constexpr std::uint64_t kEvents = 100;

bool io_uring_available(std::string& why) {
  auto b = BatchSend::open(8);
  if (!b) why = b.error().message;
  return b.ok();
}

struct BatchCase {
  const char* name;
  bool io_uring;
  std::uint32_t threads;
};

class ServerBatch : public ServerFixture, public ::testing::WithParamInterface<BatchCase> {};

TEST_P(ServerBatch, EveryClientGetsEveryEventInOrderAndIdleClientsAreWrittenInOneCall) {
  std::string why;
  if (GetParam().io_uring && !io_uring_available(why)) {
    GTEST_SKIP() << "this kernel refuses io_uring (" << why << "); the _send cases cover the path graspd takes then";
  }
  config_.io_uring = GetParam().io_uring;
  config_.delivery_threads = GetParam().threads;
  config_.max_clients = kClients + 8;
  start();
  std::vector<TestClient> clients;
  ASSERT_NO_FATAL_FAILURE(add_prediction_subscribers(clients, kClients, v1::QUEUE_DROP_OLDEST, 256));
  ASSERT_TRUE(eventually([&] { return server_->subscriber_count() == static_cast<std::size_t>(kClients); }));

  // 100 events of a few hundred bytes fit the sockets' default buffers, so no client ever falls behind: each
  // event finds every client idle.
  for (std::uint64_t i = 1; i <= kEvents; ++i) {
    v1::Prediction p;
    p.set_sequence(i);
    p.set_t_ns(static_cast<std::int64_t>(i) * 8'333'333);
    p.mutable_tag()->set_clip("S01-a30-t0" + std::to_string(i % 10));
    for (int k = 0; k < 22; ++k) p.mutable_blended()->add_angles_rad(0.001 * static_cast<double>(i * 22 + k));
    server_->publish(p);
  }
  std::vector<std::uint64_t> last(clients.size(), 0);
  std::vector<bool> exact(clients.size(), true);
  std::size_t complete = 0;
  const bool all = read_predictions_until(
      clients, std::chrono::seconds(20),
      [&](std::size_t i, const v1::Prediction& p) {
        exact[i] = exact[i] && p.sequence() == last[i] + 1 && p.dropped_before() == 0 &&
                   p.blended().angles_rad_size() == 22 &&
                   p.blended().angles_rad(21) == 0.001 * static_cast<double>(p.sequence() * 22 + 21);
        last[i] = p.sequence();
        if (p.sequence() == kEvents) ++complete;
      },
      [&] { return complete == clients.size(); });
  ASSERT_TRUE(all) << complete << " of " << clients.size() << " clients got all " << kEvents << " events";
  for (std::size_t i = 0; i < clients.size(); ++i) EXPECT_TRUE(exact[i]) << "client " << i;

  const std::uint64_t writes = static_cast<std::uint64_t>(kClients) * kEvents;
  std::cout << "[ measure  ] " << GetParam().name << ": " << server_->batched_writes() << " of " << writes
            << " writes batched, in " << server_->batch_system_calls() << " io_uring calls\n";
  if (!GetParam().io_uring) {
    EXPECT_EQ(server_->batched_writes(), 0u);
    EXPECT_EQ(server_->batch_system_calls(), 0u);
    return;
  }
  EXPECT_GE(server_->batched_writes(), writes * 9 / 10);
  // One call per event and delivery thread (a retry now and then): far fewer than one per write.
  EXPECT_LE(server_->batch_system_calls(), kEvents * GetParam().threads * 2);
}

INSTANTIATE_TEST_SUITE_P(Modes, ServerBatch,
                         ::testing::Values(BatchCase{"io_uring_one_thread", true, 1},
                                           BatchCase{"io_uring_two_threads", true, 2},
                                           BatchCase{"send_one_thread", false, 1}),
                         [](const auto& param_info) { return std::string(param_info.param.name); });

}  // namespace
}  // namespace graspd::daemon::testing
