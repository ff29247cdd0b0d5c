// Server: the event loop, accepting, Hello, fan-out of published events, status and the watchdog.
#include "daemon/server.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "core/version.hpp"
#include "daemon/systemd_glue.hpp"
#include "protocol/framing.hpp"

namespace graspd::daemon {

namespace v1 = graspd::v1;

Server::Server(Config config, ControlHandler& control, ServerOptions options)
    : config_(std::move(config)), control_(control), options_(options), watchdog_timer_(io_) {
  for (const auto& d : config_.devices) {
    v1::DeviceStatus s;
    s.set_device(d.name);
    s.set_kind(d.kind);
    s.set_path(d.selector());
    s.set_state(v1::DEVICE_STATE_OFFLINE);
    s.set_message("not opened");
    devices_[d.name] = s;
    device_order_.push_back(d.name);
  }
  started_ns_ = core::monotonic_now_ns();
}

Server::~Server() {
  stop();
  if (thread_.joinable()) thread_.join();
  for (const auto& path : unix_paths_to_remove_) ::unlink(path.c_str());
}

void Server::run() {
  io_.run();
}

void Server::start_thread() {
  thread_ = std::thread([this] { run(); });
}

void Server::stop() {
  if (stopping_.exchange(true)) return;
  asio::post(io_, [this] {
    asio::error_code ignored;
    for (auto& a : unix_acceptors_) a->close(ignored);
    for (auto& a : tcp_acceptors_) a->close(ignored);
    watchdog_timer_.cancel();
    auto sessions = sessions_;  // close_now() calls back into session_closed
    for (auto& [id, s] : sessions) s->close_now();
    io_.stop();
  });
}

void Server::add_listening(std::string what) {
  std::lock_guard lock(listening_mutex_);
  listening_.push_back(std::move(what));
}

std::vector<std::string> Server::listening_on() const {
  std::lock_guard lock(listening_mutex_);
  return listening_;
}

core::Status Server::start() {
  if (options_.socket_activation) {
    if (auto s = open_activated(); !s) return s;
  }
  if (unix_acceptors_.empty() && tcp_acceptors_.empty()) {
    if (config_.unix_listener.enabled) {
      if (auto s = open_unix(config_.unix_listener); !s) return s;
    }
    if (config_.tcp_listener.enabled) {
      if (auto s = open_tcp(config_.tcp_listener); !s) return s;
    }
  }
  if (unix_acceptors_.empty() && tcp_acceptors_.empty()) {
    return core::make_error("no listener: listen.unix and listen.tcp are disabled and no socket was passed by systemd");
  }
  for (auto& a : unix_acceptors_) accept_loop(*a, Transport::unix_socket);
  for (auto& a : tcp_acceptors_) accept_loop(*a, Transport::tcp);
  return core::ok_status();
}

template <class Acceptor>
void Server::accept_loop(Acceptor& acceptor, Transport transport) {
  acceptor.async_accept([this, &acceptor, transport](const asio::error_code& ec, typename Acceptor::protocol_type::socket s) {
    if (ec == asio::error::operation_aborted || stopping_) return;
    if (ec) {
      // EMFILE and friends: say so, back off briefly instead of spinning, and keep accepting.
      spdlog::warn("accept: {}", ec.message());
      auto timer = std::make_shared<asio::steady_timer>(io_, std::chrono::milliseconds(100));
      timer->async_wait([this, &acceptor, transport, timer](const asio::error_code&) {
        if (!stopping_) accept_loop(acceptor, transport);
      });
      return;
    }
    std::string peer = transport == Transport::unix_socket ? "unix" : "tcp";
    asio::error_code pe;
    if constexpr (std::is_same_v<Acceptor, asio::ip::tcp::acceptor>) {
      const auto ep = s.remote_endpoint(pe);
      if (!pe) peer = fmt::format("tcp {}:{}", ep.address().to_string(), ep.port());
    }
    on_accept(ClientSession::Socket(std::move(s)), transport, std::move(peer));
    accept_loop(acceptor, transport);
  });
}

void Server::on_accept(ClientSession::Socket socket, Transport transport, std::string peer) {
  if (config_.send_buffer_bytes > 0) {
    asio::error_code ignored;
    socket.set_option(asio::socket_base::send_buffer_size(static_cast<int>(config_.send_buffer_bytes)), ignored);
  }
  const auto id = next_id_++;
  auto session = std::make_shared<ClientSession>(static_cast<SessionHost&>(*this), std::move(socket), id, transport, peer);
  sessions_[id] = session;
  if (admitted_ >= config_.max_clients) {
    spdlog::warn("client {} ({}): refused, {} clients is the cap (server.max_clients)", id, peer, config_.max_clients);
    counted_[id] = false;
    session->reject(v1::ERROR_TOO_MANY_CLIENTS,
                    fmt::format("this server takes at most {} clients (server.max_clients)", config_.max_clients));
    return;
  }
  counted_[id] = true;
  ++admitted_;
  clients_ = admitted_;
  spdlog::debug("client {} ({}): connected", id, peer);
  session->start(make_hello());
}

void Server::session_closed(std::uint64_t id) {
  // Called from inside the session; erase later so the session is not destroyed under its own feet.
  asio::post(io_, [this, id] {
    const auto it = sessions_.find(id);
    if (it == sessions_.end()) return;
    dropped_total_ += it->second->dropped_total();
    sessions_.erase(it);
    if (counted_[id]) --admitted_;
    counted_.erase(id);
    clients_ = admitted_;
    subscriptions_changed();
    spdlog::debug("client {}: closed", id);
  });
}

void Server::subscriptions_changed() {
  std::size_t n = 0;
  for (const auto& [id, s] : sessions_) n += (s->has_subscriptions() && !s->closing()) ? 1 : 0;
  subscribers_ = n;
}

v1::ServerMessage Server::make_hello() const {
  v1::ServerMessage m;
  auto* h = m.mutable_hello();
  h->set_protocol_version(protocol::kProtocolVersion);
  h->set_server_name(config_.server_name);
  h->set_server_version(core::kVersion);
  h->set_max_message_bytes(config_.max_message_bytes);
  for (const auto& name : device_order_) {
    const auto& s = devices_.at(name);
    auto* d = h->add_devices();
    d->set_name(s.device());
    d->set_kind(s.kind());
    d->set_path(s.path());
    d->set_state(s.state());
  }
  return m;
}

void Server::fill_status(v1::ServerStatus& status) {
  status.set_server_version(core::kVersion);
  status.set_uptime_ns(core::monotonic_now_ns() - started_ns_);
  for (const auto& name : device_order_) *status.add_devices() = devices_.at(name);
  status.set_clients(static_cast<std::uint32_t>(clients_.load()));
  status.set_subscribers(static_cast<std::uint32_t>(subscribers_.load()));
  control_.fill_status(status);
}

void Server::post_event(std::shared_ptr<v1::ServerMessage> message, v1::Stream stream) {
  if (stopping_) return;
  auto out = make_outgoing(std::move(message), true, config_.max_message_bytes);
  if (out.frame->empty()) {
    spdlog::warn("publish: an event over {} bytes (server.max_message_bytes) was not sent", config_.max_message_bytes);
    return;
  }
  asio::post(io_, [this, out = std::move(out), stream] {
    for (const auto& [id, s] : sessions_) s->deliver(out, stream);
  });
}

void Server::publish(const v1::Prediction& prediction) {
  auto m = std::make_shared<v1::ServerMessage>();
  *m->mutable_prediction() = prediction;
  post_event(std::move(m), v1::STREAM_PREDICTIONS);
}

void Server::publish(const v1::FusedFrame& frame) {
  auto m = std::make_shared<v1::ServerMessage>();
  *m->mutable_fused_frame() = frame;
  post_event(std::move(m), v1::STREAM_FUSED_FRAMES);
}

void Server::publish(const v1::DeviceStatus& status) {
  asio::post(io_, [this, status] {
    auto [it, added] = devices_.try_emplace(status.device(), status);
    if (added) device_order_.push_back(status.device());
    else it->second = status;
  });
  auto m = std::make_shared<v1::ServerMessage>();
  *m->mutable_device_status() = status;
  post_event(std::move(m), v1::STREAM_DEVICE_STATUS);
}

void Server::publish(const v1::SessionEvent& event) {
  auto m = std::make_shared<v1::ServerMessage>();
  *m->mutable_session_event() = event;
  post_event(std::move(m), v1::STREAM_SESSION_EVENTS);
}

std::string Server::status_line() const {
  return fmt::format("{} clients, {} subscribers, {} events dropped for slow clients", clients_.load(),
                     subscribers_.load(), dropped_total_.load());
}

void Server::enable_watchdog(core::Nanos interval_ns) {
  watchdog_interval_ns_ = interval_ns;
  asio::post(io_, [this] { watchdog_tick(); });
}

void Server::watchdog_tick() {
  // Sent from the loop itself: if the loop wedges, the pings stop and systemd restarts the service.
  if (auto r = sd_notify(fmt::format("WATCHDOG=1\nSTATUS={}", status_line())); !r) spdlog::warn("{}", r.error().message);
  watchdog_timer_.expires_after(std::chrono::nanoseconds(watchdog_interval_ns_ / 2));
  watchdog_timer_.async_wait([this](const asio::error_code& ec) {
    if (!ec) watchdog_tick();
  });
}

}  // namespace graspd::daemon
