// Server listeners: the Unix socket (stale-file handling, mode, group), TCP (loopback unless allowed), and the
// sockets systemd passes by socket activation.
#include <grp.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "daemon/server.hpp"
#include "daemon/systemd_glue.hpp"

namespace graspd::daemon {
namespace {

// True when something accepts connections at `path` (another graspd): then we must not steal the path.
bool someone_listens(const std::string& path) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return false;
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::strncpy(addr.sun_path, path.c_str(), sizeof addr.sun_path - 1);
  const bool ok = ::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) == 0;
  ::close(fd);
  return ok;
}

core::Status prepare_unix_path(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto parent = fs::path(path).parent_path();
  if (!fs::exists(parent, ec)) {
    fs::create_directories(parent, ec);
    if (ec) return core::make_error(fmt::format("listen.unix.path {}: create {}: {}", path, parent.string(), ec.message()));
  }
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0) return core::ok_status();
  if (!S_ISSOCK(st.st_mode)) {
    return core::make_error(fmt::format("listen.unix.path {}: exists and is not a socket; not replacing it", path));
  }
  if (someone_listens(path)) {
    return core::make_error(fmt::format("listen.unix.path {}: another server is listening there", path));
  }
  ::unlink(path.c_str());  // a stale socket from a previous run
  return core::ok_status();
}

core::Status apply_mode_and_group(const UnixListenerConfig& c) {
  if (::chmod(c.path.c_str(), c.mode) != 0) {
    return core::make_error(fmt::format("listen.unix.mode: chmod {:o} {}: {}", c.mode, c.path, std::strerror(errno)), errno);
  }
  if (c.group.empty()) return core::ok_status();
  std::vector<char> buf(16384);
  group g{};
  group* found = nullptr;
  if (::getgrnam_r(c.group.c_str(), &g, buf.data(), buf.size(), &found) != 0 || !found) {
    // Another group than the default is config_warnings' (graspd says it at warn at start): not said twice.
    const auto level = c.group == UnixListenerConfig{}.group ? spdlog::level::info : spdlog::level::debug;
    spdlog::log(level, "listen.unix.group: no group '{}' on this host; {} keeps the process's group", c.group, c.path);
    return core::ok_status();
  }
  if (::chown(c.path.c_str(), static_cast<uid_t>(-1), found->gr_gid) != 0) {
    return core::make_error(fmt::format("listen.unix.group: chown {}:{}: {}", c.path, c.group, std::strerror(errno)), errno);
  }
  return core::ok_status();
}

}  // namespace

core::Status Server::open_unix(const UnixListenerConfig& c) {
  if (auto s = prepare_unix_path(c.path); !s) return s;
  asio::error_code ec;
  auto acceptor = std::make_unique<asio::local::stream_protocol::acceptor>(io_);
  acceptor->open(asio::local::stream_protocol(), ec);
  if (!ec) acceptor->bind(asio::local::stream_protocol::endpoint(c.path), ec);
  if (ec) return core::make_error(fmt::format("listen.unix.path {}: bind: {}", c.path, ec.message()), ec.value());
  unix_paths_to_remove_.push_back(c.path);
  if (auto s = apply_mode_and_group(c); !s) return s;
  acceptor->listen(asio::socket_base::max_listen_connections, ec);
  if (ec) return core::make_error(fmt::format("listen.unix.path {}: listen: {}", c.path, ec.message()), ec.value());
  unix_acceptors_.push_back(std::move(acceptor));
  add_listening("unix:" + c.path);
  spdlog::info("listening on unix:{} (mode {:04o})", c.path, c.mode);
  return core::ok_status();
}

core::Status Server::open_tcp(const TcpListenerConfig& c) {
  asio::error_code ec;
  const auto address = asio::ip::make_address(c.address, ec);
  if (ec) return core::make_error(fmt::format("listen.tcp.address '{}': {}", c.address, ec.message()));
  if (!address.is_loopback() && !c.allow_remote) {
    return core::make_error(fmt::format("listen.tcp.address '{}' is not loopback and listen.tcp.allow_remote is false", c.address));
  }
  const asio::ip::tcp::endpoint endpoint(address, c.port);
  auto acceptor = std::make_unique<asio::ip::tcp::acceptor>(io_);
  acceptor->open(endpoint.protocol(), ec);
  if (!ec) acceptor->set_option(asio::socket_base::reuse_address(true), ec);
  if (!ec) acceptor->bind(endpoint, ec);
  if (!ec) acceptor->listen(asio::socket_base::max_listen_connections, ec);
  if (ec) {
    return core::make_error(fmt::format("listen.tcp {}:{}: bind/listen: {}", c.address, c.port, ec.message()), ec.value());
  }
  const auto bound = acceptor->local_endpoint(ec);
  tcp_port_ = bound.port();
  tcp_acceptors_.push_back(std::move(acceptor));
  add_listening(fmt::format("tcp:{}:{}", c.address, bound.port()));
  spdlog::info("listening on tcp:{}:{}{}", c.address, bound.port(), config_.token.empty() ? " (no control: no token)" : "");
  return core::ok_status();
}

core::Status Server::open_activated() {
  auto sockets = take_activated_sockets();
  if (!sockets) return sockets.error();
  for (const auto& s : *sockets) {
    asio::error_code ec;
    if (s.family == AF_UNIX) {
      auto a = std::make_unique<asio::local::stream_protocol::acceptor>(io_);
      a->assign(asio::local::stream_protocol(), s.fd, ec);
      if (ec) return core::make_error(fmt::format("socket activation: fd {} ({}): {}", s.fd, s.address, ec.message()));
      unix_acceptors_.push_back(std::move(a));
      add_listening("unix:" + s.address);
    } else if (s.family == AF_INET || s.family == AF_INET6) {
      auto a = std::make_unique<asio::ip::tcp::acceptor>(io_);
      a->assign(s.family == AF_INET ? asio::ip::tcp::v4() : asio::ip::tcp::v6(), s.fd, ec);
      if (ec) return core::make_error(fmt::format("socket activation: fd {} ({}): {}", s.fd, s.address, ec.message()));
      tcp_port_ = a->local_endpoint(ec).port();
      tcp_acceptors_.push_back(std::move(a));
      add_listening("tcp:" + s.address);
    } else {
      return core::make_error(fmt::format("socket activation: fd {}: address family {} is not Unix or IP", s.fd, s.family));
    }
    spdlog::info("listening on {} (from systemd, fd {})", s.address, s.fd);
  }
  return core::ok_status();
}

}  // namespace graspd::daemon
