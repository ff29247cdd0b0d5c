// 200 subscribers, one deliberately slow: the others get every prediction in order with no drops, in bounded
// time; the slow one is treated as its policy says, with every dropped event accounted for.
#include "server_fixture.hpp"

namespace graspd::daemon::testing {
namespace {

namespace v1 = graspd::v1;

constexpr int kSubscribers = 200;
constexpr std::uint64_t kPredictions = 400;

v1::Prediction big_prediction(std::uint64_t sequence) {
  v1::Prediction p;
  p.set_sequence(sequence);
  p.set_t_ns(static_cast<std::int64_t>(sequence) * 8'333'333);
  p.mutable_tag()->set_clip("S01-a60-t07");
  for (auto* h : {p.mutable_chosen(), p.mutable_blended()}) {
    for (int i = 0; i < 22; ++i) h->add_angles_rad(0.01 * i + 1e-9 * static_cast<double>(sequence));
    for (int k = 0; k < 8; ++k) {
      auto* v = h->add_keypoints();
      v->set_x(0.1 * k);
      v->set_y(0.2 * k);
      v->set_z(1.0 + 0.01 * static_cast<double>(sequence));
    }
  }
  return p;
}

// Why this kernel refuses io_uring, if it does (then the server writes with send(2) and says so).
const std::optional<core::Error>& io_uring_refused() {
  static const std::optional<core::Error> why = [] {
    auto b = BatchSend::open(8);
    return b ? std::optional<core::Error>{} : std::optional<core::Error>{b.error()};
  }();
  return why;
}

struct FastReader {
  std::uint64_t received = 0;
  std::uint64_t last_sequence = 0;
  bool in_order = true;
  bool any_dropped = false;
};

// Reads every fast client on one thread with poll() until each has all predictions or the deadline passes.
bool read_all(std::vector<TestClient>& clients, std::vector<FastReader>& state, std::chrono::seconds within) {
  std::size_t complete = 0;
  return read_predictions_until(
      clients, within,
      [&](std::size_t i, const v1::Prediction& p) {
        auto& s = state[i];
        s.in_order &= p.sequence() == s.last_sequence + 1;
        s.any_dropped |= p.dropped_before() != 0;
        s.last_sequence = p.sequence();
        if (++s.received == kPredictions) ++complete;
      },
      [&] { return complete == clients.size(); });
}

struct SlowCase {
  const char* name;
  v1::DeliveryPolicy policy;
  std::uint32_t queue;
  bool io_uring;  // server.io_uring: the fan-out batched through io_uring, or one send(2) per client
};

class SlowSubscriber : public ServerFixture, public ::testing::WithParamInterface<SlowCase> {};

TEST_P(SlowSubscriber, OthersAreUnaffectedAndTheSlowOneFollowsItsPolicy) {
  config_.max_clients = kSubscribers + 8;
  config_.queue.max_size = 4096;
  config_.send_buffer_bytes = 16 * 1024;  // so the kernel holds little for the slow client
  config_.io_uring = GetParam().io_uring;
  start();
  std::vector<TestClient> fast;
  ASSERT_NO_FATAL_FAILURE(add_prediction_subscribers(fast, kSubscribers - 1, v1::QUEUE_DROP_OLDEST, 1024));
  v1::ServerMessage m;
  auto slow = connected_unix();
  ASSERT_TRUE(slow.send(subscribe({v1::STREAM_PREDICTIONS}, GetParam().policy, GetParam().queue)));
  ASSERT_TRUE(eventually([&] { return server_->subscriber_count() == kSubscribers; }));

  const auto t0 = std::chrono::steady_clock::now();
  std::thread publisher([&] {
    for (std::uint64_t i = 1; i <= kPredictions; ++i) server_->publish(big_prediction(i));
  });
  std::vector<FastReader> state(fast.size());
  const bool all = read_all(fast, state, std::chrono::seconds(30));
  publisher.join();
  const auto elapsed_ms = std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - t0);
  ASSERT_TRUE(all) << "not every fast subscriber got all " << kPredictions << " predictions within 30 s";
  for (std::size_t i = 0; i < state.size(); ++i) {
    EXPECT_EQ(state[i].received, kPredictions) << "subscriber " << i;
    EXPECT_TRUE(state[i].in_order) << "subscriber " << i;
    EXPECT_FALSE(state[i].any_dropped) << "subscriber " << i;
  }
  std::cout << "[ measure  ] " << fast.size() << " fast subscribers x " << kPredictions << " predictions in "
            << elapsed_ms.count() << " ms; " << server_->batched_writes() << " writes batched in "
            << server_->batch_system_calls() << " io_uring calls\n";
  if (!GetParam().io_uring) {
    EXPECT_EQ(server_->batched_writes(), 0u) << "server.io_uring = false must write with send(2) only";
  } else if (io_uring_refused()) {
    std::cout << "[ skipped  ] the batched path: " << io_uring_refused()->message << "\n";
  } else {
    // This burst fills the 16 KiB send buffers, so clients move between the batch (idle) and their own
    // asynchronous writes (behind); both paths ran, and every fast client still got everything in order.
    EXPECT_GT(server_->batched_writes(), 0u);
    EXPECT_LT(server_->batch_system_calls(), server_->batched_writes());
  }

  // Now the slow client reads what it was left with.
  std::uint64_t received = 0, dropped = 0, last = 0;
  bool in_order = true, got_slow_error = false;
  ASSERT_EQ(slow.read(m), ReadStatus::message);
  ASSERT_TRUE(m.has_subscribe_reply());
  for (;;) {
    const auto s = slow.read(m, std::chrono::seconds(5));
    if (s != ReadStatus::message) break;
    if (m.has_error()) {
      got_slow_error = m.error().code() == v1::ERROR_SLOW_CONSUMER;
      continue;
    }
    ASSERT_TRUE(m.has_prediction());
    ++received;
    dropped += m.prediction().dropped_before();
    in_order &= m.prediction().sequence() == last + m.prediction().dropped_before() + 1;
    last = m.prediction().sequence();
    if (last == kPredictions) break;
  }
  EXPECT_TRUE(in_order);
  if (GetParam().policy == v1::DISCONNECT_WHEN_SLOW) {
    EXPECT_TRUE(got_slow_error) << "received " << received;
    EXPECT_LT(received, kPredictions);
    EXPECT_EQ(dropped, 0u) << "this policy never drops, it disconnects";
    EXPECT_EQ(slow.read(m), ReadStatus::eof);
  } else {
    EXPECT_FALSE(got_slow_error);
    EXPECT_GT(dropped, 0u) << "the slow client should have lost some";
    EXPECT_EQ(received + dropped, kPredictions) << "every prediction is either delivered or counted as dropped";
    EXPECT_EQ(last, kPredictions) << "the newest is never the one dropped";
  }
  std::cout << "[ measure  ] slow " << GetParam().name << ": received " << received << ", dropped " << dropped << "\n";
}

INSTANTIATE_TEST_SUITE_P(Policies, SlowSubscriber,
                         ::testing::Values(SlowCase{"queue_drop_oldest", v1::QUEUE_DROP_OLDEST, 8, true},
                                           SlowCase{"latest_only", v1::LATEST_ONLY, 0, true},
                                           SlowCase{"disconnect_when_slow", v1::DISCONNECT_WHEN_SLOW, 8, true},
                                           SlowCase{"queue_drop_oldest_send", v1::QUEUE_DROP_OLDEST, 8, false},
                                           SlowCase{"latest_only_send", v1::LATEST_ONLY, 0, false},
                                           SlowCase{"disconnect_when_slow_send", v1::DISCONNECT_WHEN_SLOW, 8, false}),
                         [](const auto& param_info) { return std::string(param_info.param.name); });

}  // namespace
}  // namespace graspd::daemon::testing
