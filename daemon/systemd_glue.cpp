// sd_notify, watchdog interval and socket activation, written against the documented environment protocol.
#include "daemon/systemd_glue.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

#include <fmt/format.h>

namespace graspd::daemon {
namespace {

constexpr int kListenFdsStart = 3;

std::optional<long long> env_number(const char* name) {
  const char* v = std::getenv(name);
  if (!v || !*v) return std::nullopt;
  char* end = nullptr;
  errno = 0;
  const long long n = std::strtoll(v, &end, 10);
  if (errno != 0 || *end != '\0') return std::nullopt;
  return n;
}

std::vector<std::string> split_names(const char* names) {
  std::vector<std::string> out;
  if (!names) return out;
  std::string s(names);
  std::size_t start = 0;
  for (;;) {
    const auto colon = s.find(':', start);
    out.push_back(s.substr(start, colon == std::string::npos ? std::string::npos : colon - start));
    if (colon == std::string::npos) break;
    start = colon + 1;
  }
  return out;
}

std::string describe_address(int fd, int& family) {
  sockaddr_storage ss{};
  socklen_t len = sizeof ss;
  if (getsockname(fd, reinterpret_cast<sockaddr*>(&ss), &len) != 0) return "?";
  family = ss.ss_family;
  char buf[INET6_ADDRSTRLEN] = {};
  if (ss.ss_family == AF_UNIX) {
    const auto* un = reinterpret_cast<const sockaddr_un*>(&ss);
    return len > offsetof(sockaddr_un, sun_path) ? std::string(un->sun_path) : std::string("(unnamed)");
  }
  if (ss.ss_family == AF_INET) {
    const auto* in = reinterpret_cast<const sockaddr_in*>(&ss);
    inet_ntop(AF_INET, &in->sin_addr, buf, sizeof buf);
    return fmt::format("{}:{}", buf, ntohs(in->sin_port));
  }
  if (ss.ss_family == AF_INET6) {
    const auto* in6 = reinterpret_cast<const sockaddr_in6*>(&ss);
    inet_ntop(AF_INET6, &in6->sin6_addr, buf, sizeof buf);
    return fmt::format("[{}]:{}", buf, ntohs(in6->sin6_port));
  }
  return "?";
}

}  // namespace

core::Result<NotifyResult> sd_notify(const std::string& state) {
  const char* path = std::getenv("NOTIFY_SOCKET");
  if (!path || !*path) return NotifyResult{false};
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  const std::size_t n = std::strlen(path);
  if (n >= sizeof addr.sun_path) return core::make_error(fmt::format("sd_notify: NOTIFY_SOCKET '{}' is too long", path));
  std::memcpy(addr.sun_path, path, n);
  if (path[0] == '@') addr.sun_path[0] = '\0';  // abstract namespace
  const auto len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + n);
  const int fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return core::make_error(fmt::format("sd_notify: socket: {}", std::strerror(errno)), errno);
  const auto sent = sendto(fd, state.data(), state.size(), MSG_NOSIGNAL, reinterpret_cast<const sockaddr*>(&addr), len);
  const int err = errno;
  close(fd);
  if (sent < 0) return core::make_error(fmt::format("sd_notify: send to {}: {}", path, std::strerror(err)), err);
  return NotifyResult{true};
}

std::optional<core::Nanos> watchdog_interval_ns() {
  const auto usec = env_number("WATCHDOG_USEC");
  if (!usec || *usec <= 0) return std::nullopt;
  if (const auto pid = env_number("WATCHDOG_PID"); pid && *pid != getpid()) return std::nullopt;
  return static_cast<core::Nanos>(*usec) * core::kNsPerUs;
}

core::Result<std::vector<ActivatedSocket>> take_activated_sockets() {
  std::vector<ActivatedSocket> out;
  const auto pid = env_number("LISTEN_PID");
  const auto count = env_number("LISTEN_FDS");
  const auto names = split_names(std::getenv("LISTEN_FDNAMES"));
  unsetenv("LISTEN_PID");
  unsetenv("LISTEN_FDS");
  unsetenv("LISTEN_FDNAMES");
  if (!pid || !count || *pid != getpid() || *count <= 0) return out;
  for (int fd = kListenFdsStart; fd < kListenFdsStart + *count; ++fd) {
    int type = 0, listening = 0;
    socklen_t len = sizeof type;
    if (getsockopt(fd, SOL_SOCKET, SO_TYPE, &type, &len) != 0) {
      return core::make_error(fmt::format("socket activation: fd {}: not a socket ({})", fd, std::strerror(errno)), errno);
    }
    len = sizeof listening;
    if (type != SOCK_STREAM || getsockopt(fd, SOL_SOCKET, SO_ACCEPTCONN, &listening, &len) != 0 || !listening) {
      return core::make_error(fmt::format("socket activation: fd {}: not a listening stream socket", fd));
    }
    fcntl(fd, F_SETFD, fcntl(fd, F_GETFD) | FD_CLOEXEC);
    ActivatedSocket s;
    s.fd = fd;
    s.address = describe_address(fd, s.family);
    const auto i = static_cast<std::size_t>(fd - kListenFdsStart);
    if (i < names.size()) s.name = names[i];
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace graspd::daemon
