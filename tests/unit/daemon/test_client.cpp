// TestClient: poll()-bounded reads through the project's FrameDecoder.
#include "test_client.hpp"

#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace graspd::daemon::testing {

TestClient TestClient::unix_socket(const std::string& path, int receive_buffer_bytes) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (receive_buffer_bytes > 0) setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &receive_buffer_bytes, sizeof receive_buffer_bytes);
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::strncpy(a.sun_path, path.c_str(), sizeof a.sun_path - 1);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return TestClient(-1);
  }
  return TestClient(fd);
}

TestClient TestClient::tcp(std::uint16_t port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return TestClient(-1);
  }
  return TestClient(fd);
}

TestClient::TestClient(TestClient&& other) noexcept : fd_(other.fd_), decoder_(std::move(other.decoder_)) { other.fd_ = -1; }

TestClient::~TestClient() {
  if (fd_ >= 0) ::close(fd_);
}

bool TestClient::send_raw(const std::string& bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const auto n = ::send(fd_, bytes.data() + done, bytes.size() - done, MSG_NOSIGNAL);
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

bool TestClient::send(const graspd::v1::ClientMessage& message) {
  auto frame = protocol::encode_frame(message);
  return frame && send_raw(*frame);
}

void TestClient::shutdown_write() { ::shutdown(fd_, SHUT_WR); }

ReadStatus TestClient::read(graspd::v1::ServerMessage& out, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    const auto r = decoder_.next(out);
    if (r.status == protocol::DecodeStatus::frame) return ReadStatus::message;
    if (r.status != protocol::DecodeStatus::need_more) return ReadStatus::error;
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) return ReadStatus::timeout;
    pollfd p{fd_, POLLIN, 0};
    const int pr = ::poll(&p, 1, static_cast<int>(left.count()));
    if (pr == 0) return ReadStatus::timeout;
    if (pr < 0) return ReadStatus::error;
    char buf[65536];
    const auto n = ::recv(fd_, buf, sizeof buf, 0);
    if (n == 0) return ReadStatus::eof;
    if (n < 0) return errno == ECONNRESET ? ReadStatus::eof : ReadStatus::error;
    decoder_.feed(buf, static_cast<std::size_t>(n));
  }
}

ReadStatus TestClient::read_non_event(graspd::v1::ServerMessage& out, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    const auto s = read(out, std::max(left, std::chrono::milliseconds(0)));
    if (s != ReadStatus::message) return s;
    if (!out.has_prediction() && !out.has_fused_frame() && !out.has_device_status() && !out.has_session_event()) {
      return s;
    }
  }
}

graspd::v1::ClientMessage subscribe(std::initializer_list<graspd::v1::Stream> streams, graspd::v1::DeliveryPolicy policy,
                                    std::uint32_t queue_size, std::uint64_t request_id) {
  graspd::v1::ClientMessage m;
  m.set_request_id(request_id);
  for (auto s : streams) m.mutable_subscribe()->add_streams(s);
  m.mutable_subscribe()->set_policy(policy);
  m.mutable_subscribe()->set_queue_size(queue_size);
  return m;
}

}  // namespace graspd::daemon::testing
