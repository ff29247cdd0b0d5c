// Server limits: malformed frames are answered with an Error and closed while the server keeps serving; control
// over TCP needs the token; the client cap refuses the extra client.
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <thread>

#include "server_fixture.hpp"

namespace graspd::daemon::testing {
namespace {

namespace v1 = graspd::v1;

struct Malformed {
  const char* name;
  std::string bytes;
  bool then_close_write;  // the client ends its stream after the bytes (truncation)
  v1::ErrorCode expected;
};

std::string varint(std::uint64_t v) {
  std::string s;
  protocol::append_varint(v, s);
  return s;
}

std::vector<Malformed> malformed_cases() {
  std::string unknown;  // a ClientMessage holding only field 999: a request from a newer protocol
  protocol::append_varint((999u << 3) | 0u, unknown);
  protocol::append_varint(1, unknown);
  return {
      {"oversize_length_prefix", varint((1u << 20) + 1), false, v1::ERROR_MESSAGE_TOO_LARGE},
      {"huge_length_prefix_with_body_bytes", varint(1ull << 40) + std::string(100, 'x'), false, v1::ERROR_MESSAGE_TOO_LARGE},
      {"garbage_protobuf", varint(5) + std::string("\xff\xff\xff\xff\xff", 5), false, v1::ERROR_BAD_MESSAGE},
      {"truncated_frame", varint(100) + std::string(10, '\x08'), true, v1::ERROR_MALFORMED_FRAME},
      {"truncated_length_prefix", std::string("\x80\x80", 2), true, v1::ERROR_MALFORMED_FRAME},
      {"runaway_varint", std::string(11, '\xff'), false, v1::ERROR_MALFORMED_FRAME},
      {"unknown_message", varint(unknown.size()) + unknown, false, v1::ERROR_UNKNOWN_MESSAGE},
      {"empty_envelope", varint(0), false, v1::ERROR_UNKNOWN_MESSAGE},
  };
}

class MalformedInput : public ServerFixture, public ::testing::WithParamInterface<Malformed> {};

TEST_P(MalformedInput, IsAnsweredWithAnErrorAndClosedWhileOthersAreServed) {
  start();
  // A subscriber that is already there keeps receiving through all of it.
  auto bystander = connected_unix();
  ASSERT_TRUE(bystander.send(subscribe({v1::STREAM_PREDICTIONS}, v1::QUEUE_DROP_OLDEST, 16)));
  v1::ServerMessage m;
  ASSERT_EQ(bystander.read(m), ReadStatus::message);
  ASSERT_TRUE(eventually([&] { return server_->subscriber_count() == 1; }));

  for (bool over_tcp : {false, true}) {
    auto bad = over_tcp ? tcp_client() : unix_client();
    ASSERT_EQ(bad.read(m), ReadStatus::message);
    ASSERT_TRUE(m.has_hello());
    ASSERT_TRUE(bad.send_raw(GetParam().bytes));
    if (GetParam().then_close_write) bad.shutdown_write();
    ASSERT_EQ(bad.read(m), ReadStatus::message) << (over_tcp ? "tcp" : "unix");
    ASSERT_TRUE(m.has_error()) << m.DebugString();
    EXPECT_EQ(m.error().code(), GetParam().expected) << m.error().message();
    EXPECT_FALSE(m.error().message().empty());
    EXPECT_EQ(bad.read(m), ReadStatus::eof) << "the server closes after the Error";
  }

  auto next = unix_client();
  ASSERT_EQ(next.read(m), ReadStatus::message);
  EXPECT_TRUE(m.has_hello()) << "the server still accepts";
  v1::Prediction p;
  p.set_sequence(77);
  server_->publish(p);
  ASSERT_EQ(bystander.read(m), ReadStatus::message);
  EXPECT_EQ(m.prediction().sequence(), 77u);
}

INSTANTIATE_TEST_SUITE_P(Frames, MalformedInput, ::testing::ValuesIn(malformed_cases()),
                         [](const auto& param_info) { return std::string(param_info.param.name); });

TEST_F(ServerFixture, OversizeIsAnsweredBeforeTheBodyArrives) {
  start();
  auto c = unix_client();
  v1::ServerMessage m;
  ASSERT_EQ(c.read(m), ReadStatus::message);
  ASSERT_TRUE(c.send_raw(varint(512u << 20)));  // 512 MiB announced, not one body byte sent
  ASSERT_EQ(c.read(m, std::chrono::seconds(2)), ReadStatus::message);
  EXPECT_EQ(m.error().code(), v1::ERROR_MESSAGE_TOO_LARGE);
  EXPECT_NE(m.error().message().find("536870912"), std::string::npos) << m.error().message();
}

TEST_F(ServerFixture, SmallerConfiguredMessageCapIsEnforced) {
  config_.max_message_bytes = 1024;
  start();
  auto c = unix_client();
  v1::ServerMessage m;
  ASSERT_EQ(c.read(m), ReadStatus::message);
  EXPECT_EQ(m.hello().max_message_bytes(), 1024u);
  v1::ClientMessage big;
  big.mutable_load_tree()->set_path(std::string(2000, 'p'));
  ASSERT_TRUE(c.send(big));
  ASSERT_EQ(c.read(m), ReadStatus::message);
  EXPECT_EQ(m.error().code(), v1::ERROR_MESSAGE_TOO_LARGE);
}

TEST_F(ServerFixture, AFrameThatStallsHalfwayIsAnsweredAndClosed) {
  ServerOptions o;
  o.partial_frame_timeout_ns = 200 * core::kNsPerMs;
  start(o);
  auto c = unix_client();
  v1::ServerMessage m;
  ASSERT_EQ(c.read(m), ReadStatus::message);
  ASSERT_TRUE(c.send_raw(varint(50) + std::string(20, '\x08')));  // 20 of 50 bytes, then silence
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(c.read(m, std::chrono::seconds(5)), ReadStatus::message);
  EXPECT_GE(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(150));
  EXPECT_EQ(m.error().code(), v1::ERROR_MALFORMED_FRAME);
  EXPECT_NE(m.error().message().find("incomplete after 200 ms"), std::string::npos) << m.error().message();
  EXPECT_EQ(c.read(m), ReadStatus::eof);
}

TEST_F(ServerFixture, AClientThatSendsManyRequestsWithoutReadingGetsEveryReplyLater) {
  config_.send_buffer_bytes = 8192;
  start();
  auto c = unix_client();
  v1::ServerMessage m;
  ASSERT_EQ(c.read(m), ReadStatus::message);
  constexpr std::uint64_t kRequests = 3000;  // far more replies than the socket and the control bound hold
  std::atomic<bool> sent_all{false};
  std::thread sender([&] {
    for (std::uint64_t i = 1; i <= kRequests; ++i) {
      v1::ClientMessage r;
      r.set_request_id(i);
      r.mutable_get_status();
      if (!c.send(r)) return;
    }
    sent_all = true;
  });
  // While nobody reads the replies the server stops reading requests, so the sender blocks. (Without that
  // back-pressure the server would swallow all of them within milliseconds and queue 3000 replies.)
  EXPECT_FALSE(eventually([&] { return sent_all.load(); }, std::chrono::milliseconds(300)));
  std::uint64_t next = 1;
  while (next <= kRequests && c.read(m, std::chrono::seconds(10)) == ReadStatus::message) {
    ASSERT_TRUE(m.has_reply()) << m.DebugString();
    ASSERT_EQ(m.reply().request_id(), next);
    ++next;
  }
  sender.join();
  EXPECT_EQ(next, kRequests + 1);
}

v1::ClientMessage control_request(std::uint64_t id) {
  v1::ClientMessage m;
  m.set_request_id(id);
  m.mutable_start_trial();
  return m;
}

v1::ClientMessage authenticate(const std::string& token) {
  v1::ClientMessage m;
  m.set_request_id(100);
  m.mutable_authenticate()->set_token(token);
  return m;
}

TEST_F(ServerFixture, ControlOverTcpNeedsTheToken) {
  config_.token = "s3cret-token";
  start();
  auto c = tcp_client();
  v1::ServerMessage m;
  ASSERT_EQ(c.read(m), ReadStatus::message);
  ASSERT_TRUE(c.send(control_request(1)));
  ASSERT_EQ(c.read(m), ReadStatus::message);
  EXPECT_EQ(m.reply().request_id(), 1u);
  EXPECT_EQ(m.reply().error().code(), v1::ERROR_UNAUTHORIZED);
  EXPECT_TRUE(handler_.names.empty()) << "the handler never saw it";
  ASSERT_TRUE(c.send(authenticate("s3cret-token")));
  ASSERT_EQ(c.read(m), ReadStatus::message);
  EXPECT_TRUE(m.reply().ok()) << m.DebugString();
  ASSERT_TRUE(c.send(control_request(2)));
  ASSERT_EQ(c.read(m), ReadStatus::message);
  EXPECT_EQ(m.reply().request_id(), 2u);
  EXPECT_TRUE(m.reply().ok()) << m.DebugString();
  EXPECT_EQ(handler_.names, (std::vector<std::string>{"start_trial"}));
}

// The server's end of `client` (same process): the socket whose peer is the client's own address.
int server_end_of(int client_fd) {
  sockaddr_storage mine{};
  socklen_t mine_len = sizeof mine;
  if (::getsockname(client_fd, reinterpret_cast<sockaddr*>(&mine), &mine_len) != 0) return -1;
  for (const auto& e : std::filesystem::directory_iterator("/proc/self/fd")) {
    const int fd = std::atoi(e.path().filename().c_str());
    sockaddr_storage peer{};
    socklen_t peer_len = sizeof peer;
    if (fd == client_fd || ::getpeername(fd, reinterpret_cast<sockaddr*>(&peer), &peer_len) != 0) continue;
    if (peer_len == mine_len && std::memcmp(&peer, &mine, mine_len) == 0) return fd;
  }
  return -1;
}

TEST_F(ServerFixture, TcpClientsAreWrittenToWithoutNagleDelays) {
  start();
  auto c = tcp_client();
  v1::ServerMessage m;
  ASSERT_EQ(c.read(m), ReadStatus::message);  // accepted and greeted: the server's socket is set up
  const int server_fd = server_end_of(c.fd());
  ASSERT_GE(server_fd, 0) << "no socket of this process has the client's address as its peer";
  int on = 0;
  socklen_t len = sizeof on;
  ASSERT_EQ(::getsockopt(server_fd, IPPROTO_TCP, TCP_NODELAY, &on, &len), 0) << std::strerror(errno);
  EXPECT_NE(on, 0) << "Nagle would hold a prediction back while the previous one is unacknowledged";
}

TEST_F(ServerFixture, WrongTokenIsAnErrorAndAClose) {
  config_.token = "s3cret-token";
  start();
  auto c = tcp_client();
  v1::ServerMessage m;
  ASSERT_EQ(c.read(m), ReadStatus::message);
  ASSERT_TRUE(c.send(authenticate("s3cret-tokem")));
  ASSERT_EQ(c.read(m), ReadStatus::message);
  EXPECT_EQ(m.error().code(), v1::ERROR_UNAUTHORIZED);
  EXPECT_EQ(c.read(m), ReadStatus::eof);
  EXPECT_TRUE(handler_.names.empty());
}

TEST_F(ServerFixture, WithoutATokenTcpHasNoControlAtAll) {
  start();
  auto c = tcp_client();
  v1::ServerMessage m;
  ASSERT_EQ(c.read(m), ReadStatus::message);
  ASSERT_TRUE(c.send(authenticate("")));
  ASSERT_EQ(c.read(m), ReadStatus::message);
  EXPECT_EQ(m.reply().error().code(), v1::ERROR_UNAUTHORIZED);
  ASSERT_TRUE(c.send(control_request(2)));
  ASSERT_EQ(c.read(m), ReadStatus::message);
  EXPECT_EQ(m.reply().error().code(), v1::ERROR_UNAUTHORIZED);
  // Read-only requests still work.
  v1::ClientMessage status;
  status.set_request_id(3);
  status.mutable_get_status();
  ASSERT_TRUE(c.send(status));
  ASSERT_EQ(c.read(m), ReadStatus::message);
  EXPECT_TRUE(m.reply().ok());
  EXPECT_TRUE(handler_.names.empty());
}

TEST_F(ServerFixture, ClientCapRefusesTheExtraClientAndFreesItsPlaceOnClose) {
  config_.max_clients = 3;
  start();
  std::vector<TestClient> clients;
  for (int i = 0; i < 3; ++i) clients.push_back(connected_unix());
  v1::ServerMessage m;
  {
    auto extra = tcp_client();
    ASSERT_EQ(extra.read(m), ReadStatus::message);
    ASSERT_TRUE(m.has_error()) << m.DebugString();
    EXPECT_EQ(m.error().code(), v1::ERROR_TOO_MANY_CLIENTS);
    EXPECT_EQ(extra.read(m), ReadStatus::eof);
  }
  EXPECT_EQ(server_->client_count(), 3u);
  clients.pop_back();
  ASSERT_TRUE(eventually([&] { return server_->client_count() == 2; }));
  auto again = unix_client();
  ASSERT_EQ(again.read(m), ReadStatus::message);
  EXPECT_TRUE(m.has_hello());
}

}  // namespace
}  // namespace graspd::daemon::testing
