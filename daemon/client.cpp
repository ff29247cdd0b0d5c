// Client: poll()-bounded blocking I/O over a Unix or TCP stream socket, framed by protocol::FrameDecoder.
#include "daemon/client.hpp"

#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <fmt/format.h>

namespace graspd::daemon {

namespace v1 = graspd::v1;

namespace {

core::Result<int> connect_unix(const std::string& path) {
  sockaddr_un a{};
  if (path.size() >= sizeof a.sun_path) return core::make_error(fmt::format("unix:{}: path too long", path));
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return core::make_error(fmt::format("unix:{}: socket: {}", path, std::strerror(errno)), errno);
  a.sun_family = AF_UNIX;
  std::memcpy(a.sun_path, path.data(), path.size());
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
    const int err = errno;
    ::close(fd);
    return core::make_error(fmt::format("unix:{}: connect: {}", path, std::strerror(err)), err);
  }
  return fd;
}

core::Result<int> connect_tcp(const std::string& hostport) {
  std::string host, port;
  if (!hostport.empty() && hostport[0] == '[') {
    const auto close = hostport.find("]:");
    if (close == std::string::npos) return core::make_error(fmt::format("tcp:{}: expected [ADDRESS]:PORT", hostport));
    host = hostport.substr(1, close - 1);
    port = hostport.substr(close + 2);
  } else {
    const auto colon = hostport.rfind(':');
    if (colon == std::string::npos) return core::make_error(fmt::format("tcp:{}: expected HOST:PORT", hostport));
    host = hostport.substr(0, colon);
    port = hostport.substr(colon + 1);
  }
  addrinfo hints{};
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* res = nullptr;
  if (const int rc = ::getaddrinfo(host.c_str(), port.c_str(), &hints, &res); rc != 0) {
    return core::make_error(fmt::format("tcp:{}: {}", hostport, gai_strerror(rc)));
  }
  int err = 0;
  for (auto* ai = res; ai; ai = ai->ai_next) {
    const int fd = ::socket(ai->ai_family, ai->ai_socktype | SOCK_CLOEXEC, ai->ai_protocol);
    if (fd < 0) continue;
    if (::connect(fd, ai->ai_addr, ai->ai_addrlen) == 0) {
      ::freeaddrinfo(res);
      return fd;
    }
    err = errno;
    ::close(fd);
  }
  ::freeaddrinfo(res);
  return core::make_error(fmt::format("tcp:{}: connect: {}", hostport, std::strerror(err)), err);
}

}  // namespace

Client::Client(int fd, std::string address) : fd_(fd), address_(std::move(address)) {}

Client::Client(Client&& o) noexcept
    : fd_(o.fd_), address_(std::move(o.address_)), next_request_id_(o.next_request_id_),
      decoder_(std::move(o.decoder_)), hello_(std::move(o.hello_)) {
  o.fd_ = -1;
}

Client& Client::operator=(Client&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = o.fd_;
    o.fd_ = -1;
    address_ = std::move(o.address_);
    next_request_id_ = o.next_request_id_;
    decoder_ = std::move(o.decoder_);
    hello_ = std::move(o.hello_);
  }
  return *this;
}

Client::~Client() {
  if (fd_ >= 0) ::close(fd_);
}

core::Result<Client> Client::connect(const std::string& address, core::Nanos timeout_ns) {
  core::Result<int> fd = core::make_error("unreachable");
  if (address.rfind("unix:", 0) == 0) fd = connect_unix(address.substr(5));
  else if (address.rfind("tcp:", 0) == 0) fd = connect_tcp(address.substr(4));
  else if (!address.empty() && address[0] == '/') fd = connect_unix(address);
  else return core::make_error(fmt::format("'{}': expected unix:PATH or tcp:HOST:PORT", address));
  if (!fd) return fd.error();
  Client c(*fd, address);
  auto first = c.read(timeout_ns);
  if (!first) return core::make_error(fmt::format("{}: waiting for Hello: {}", address, first.error().message), first.error().code);
  if (first->has_error()) return core::make_error(fmt::format("{}: server refused: {}", address, first->error().message()));
  if (!first->has_hello()) return core::make_error(fmt::format("{}: the first message is not a Hello", address));
  c.hello_ = first->hello();
  return c;
}

core::Status Client::send(v1::ClientMessage message) {
  if (message.request_id() == 0) message.set_request_id(next_request_id_++);
  auto frame = protocol::encode_frame(message, hello_.max_message_bytes() ? hello_.max_message_bytes() : protocol::kMaxFrameBytes);
  if (!frame) return frame.error();
  std::size_t done = 0;
  while (done < frame->size()) {
    const auto n = ::send(fd_, frame->data() + done, frame->size() - done, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return core::make_error(fmt::format("{}: send: {}", address_, std::strerror(errno)), errno);
    done += static_cast<std::size_t>(n);
  }
  return core::ok_status();
}

core::Result<v1::ServerMessage> Client::read(core::Nanos timeout_ns) {
  const core::Nanos deadline = core::monotonic_now_ns() + timeout_ns;
  v1::ServerMessage m;
  for (;;) {
    const auto r = decoder_.next(m);
    if (r.status == protocol::DecodeStatus::frame) return m;
    if (r.status != protocol::DecodeStatus::need_more) return core::make_error(fmt::format("{}: {}", address_, r.message()));
    const core::Nanos left = deadline - core::monotonic_now_ns();
    if (left <= 0) return core::make_error(fmt::format("{}: no message within {} ms", address_, timeout_ns / core::kNsPerMs), ETIMEDOUT);
    pollfd p{fd_, POLLIN, 0};
    const int pr = ::poll(&p, 1, static_cast<int>((left + core::kNsPerMs - 1) / core::kNsPerMs));
    if (pr < 0 && errno == EINTR) continue;
    if (pr < 0) return core::make_error(fmt::format("{}: poll: {}", address_, std::strerror(errno)), errno);
    if (pr == 0) continue;
    char buf[65536];
    const auto n = ::recv(fd_, buf, sizeof buf, 0);
    if (n == 0) return core::make_error(fmt::format("{}: the server closed the connection", address_), ECONNRESET);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return core::make_error(fmt::format("{}: recv: {}", address_, std::strerror(errno)), errno);
    decoder_.feed(buf, static_cast<std::size_t>(n));
  }
}

core::Result<v1::ServerMessage> Client::request(v1::ClientMessage message, core::Nanos timeout_ns) {
  if (message.request_id() == 0) message.set_request_id(next_request_id_++);
  const auto id = message.request_id();
  if (auto s = send(std::move(message)); !s) return s.error();
  const core::Nanos deadline = core::monotonic_now_ns() + timeout_ns;
  for (;;) {
    auto m = read(std::max<core::Nanos>(deadline - core::monotonic_now_ns(), 0));
    if (!m) return m.error();
    if (m->has_error()) {
      return core::make_error(fmt::format("{}: server error {}: {}", address_, v1::ErrorCode_Name(m->error().code()),
                                          m->error().message()));
    }
    if (m->has_reply() && m->reply().request_id() == id) return m;
    if (m->has_subscribe_reply() && m->subscribe_reply().request_id() == id) return m;
  }
}

}  // namespace graspd::daemon
