// Server: the event loop, accepting, Hello, fan-out of published events, status and the watchdog.
#include "daemon/server.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <optional>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "core/version.hpp"
#include "daemon/request_limits.hpp"
#include "daemon/systemd_glue.hpp"
#include "daemon/thread_name.hpp"
#include "protocol/framing.hpp"

namespace graspd::daemon {

namespace v1 = graspd::v1;

// One delivery shard: an event loop (the server's own for shard 0), the clients it owns (touched on that loop
// only) and the SessionHost those clients call, from that loop.
class Server::Shard final : public SessionHost {
 public:
  Shard(Server& server, asio::io_context* own) : server_(server), own_(own), io(own ? *own : server.io_) {
    if (own_) work_.emplace(asio::make_work_guard(*own_));
  }
  ~Shard() override { join(); }

  void start_thread() {
    if (own_) {
      thread_ = std::thread([this] {
        name_this_thread("deliver");
        own_->run();
      });
    }
  }
  void join() {
    if (thread_.joinable()) thread_.join();
  }
  // On this shard's loop: close every client; a shard with its own loop then lets it end.
  void close_all() {
    auto all = sessions;  // close_now() calls back into session_closed
    for (auto& [id, s] : all) s->close_now();
    if (own_) {
      work_.reset();
      own_->stop();
    }
  }
  // With a BatchSend, the writes of every idle client go out in one system call; a client already writing (or
  // with frames waiting) queues the event behind them as deliver() does.
  void deliver(const Outgoing& out, v1::Stream stream) {
    if (!batch) {
      for (const auto& [id, s] : sessions) s->deliver(out, stream);
      return;
    }
    joined_.clear();
    for (const auto& [id, s] : sessions) {
      if (s->deliver_batched(out, stream)) joined_.push_back(Joined{s.get(), 0});
    }
    std::size_t added = 0;
    for (auto& j : joined_) added += (j.bytes = j.session->prepare_batched(*batch)) > 0 ? 1 : 0;
    if (added == 0) return;
    // The sessions stay alive through this: a session that closes is erased later, from a posted handler.
    const std::span<const long> results = batch->flush();
    std::size_t k = 0;
    for (const auto& j : joined_) {
      if (j.bytes > 0) j.session->batched_written(j.bytes, results[k++]);
    }
    batched_writes += added;
    batch_calls = batch->system_calls();
    if (batch->failure()) {
      spdlog::error("delivery: {}; the clients it was writing to are closed, and this thread now uses send(2)",
                    batch->failure()->message);
      batch.reset();
    }
  }
  void add(std::uint64_t id, std::shared_ptr<ClientSession> session) {
    sessions[id] = std::move(session);
    ++clients;
  }

  // SessionHost
  const Config& config() const override { return server_.config_; }
  ControlHandler& control() override { return server_.serialized_control_; }
  void fill_status(v1::ServerStatus& status) override { server_.fill_status(status); }
  void session_closed(std::uint64_t id) override {
    // Called from inside the session; erase later so the session is not destroyed under its own feet.
    asio::post(io, [this, id] {
      const auto it = sessions.find(id);
      if (it == sessions.end()) return;
      server_.dropped_total_ += it->second->dropped_total();
      sessions.erase(it);
      --clients;
      subscriptions_changed();
      spdlog::debug("client {}: closed", id);
      asio::post(server_.io_, [s = &server_, id] { s->client_closed(id); });
    });
  }
  void subscriptions_changed() override {
    std::size_t n = 0;
    std::array<std::size_t, kStreams> per_stream{};
    for (const auto& [id, s] : sessions) {
      if (s->closing()) continue;
      n += s->has_subscriptions() ? 1 : 0;
      for (int k = 0; k < kStreams; ++k) per_stream[k] += s->subscribed_to(k) ? 1 : 0;
    }
    subscribers = n;
    for (int k = 0; k < kStreams; ++k) stream_subscribers[k] = per_stream[k];
  }
  bool wants(v1::Stream stream) const { return stream_subscribers[stream].load() > 0; }
  core::Nanos close_linger_ns() const override { return server_.options_.close_linger_ns; }
  core::Nanos partial_frame_timeout_ns() const override { return server_.options_.partial_frame_timeout_ns; }
  void run_control(std::function<void()> job) override { asio::post(server_.control_io_, std::move(job)); }
  core::Nanos slow_client_grace_ns() const override {
    return static_cast<core::Nanos>(server_.config_.slow_client_grace_ms) * core::kNsPerMs;
  }

  Server& server() { return server_; }

  static constexpr int kStreams = v1::STREAM_SESSION_EVENTS + 1;
  std::atomic<std::size_t> clients{0};
  std::atomic<std::size_t> subscribers{0};
  std::array<std::atomic<std::size_t>, kStreams> stream_subscribers{};  // this shard's clients subscribed to each
  std::unique_ptr<BatchSend> batch;            // null: one send(2) per client (io_uring off or refused)
  std::atomic<std::uint64_t> batched_writes{0};  // client writes that went through `batch`
  std::atomic<std::uint64_t> batch_calls{0};     // the io_uring_enter calls they took

 private:
  struct Joined {
    ClientSession* session;
    std::size_t bytes;
  };
  std::vector<Joined> joined_;  // deliver()'s scratch, kept to reuse its memory

  Server& server_;
  std::unique_ptr<asio::io_context> own_;
  std::optional<asio::executor_work_guard<asio::io_context::executor_type>> work_;
  std::thread thread_;

 public:
  asio::io_context& io;
  std::map<std::uint64_t, std::shared_ptr<ClientSession>> sessions;  // this shard's loop only
};

void Server::SerializedControl::handle(const v1::ClientMessage& request, v1::Reply& reply) {
  std::lock_guard lock(mutex_);
  inner_.handle(request, reply);
}

void Server::SerializedControl::fill_status(v1::ServerStatus& status) {
  std::lock_guard lock(mutex_);
  inner_.fill_status(status);
}

namespace {

// The default leaves one core to the device threads and to clients on the same host: on 2 cores, where the
// load tool measured a second delivery thread slower at 1000 subscribers (bench/RESULTS.md), that is one.
std::size_t delivery_thread_count(std::uint32_t configured) {
  if (configured > 0) return configured;
  const std::size_t cores = std::thread::hardware_concurrency();
  return std::clamp<std::size_t>(cores > 1 ? cores - 1 : 1, 1, 4);
}

}  // namespace

Server::Server(Config config, ControlHandler& control, ServerOptions options)
    : config_(std::move(config)),
      control_(control),
      options_(options),
      serialized_control_(control),
      watchdog_timer_(io_) {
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
  const std::size_t n = delivery_thread_count(config_.delivery_threads);
  for (std::size_t i = 0; i < n; ++i) {
    shards_.push_back(std::make_unique<Shard>(*this, i == 0 ? nullptr : new asio::io_context(1)));
  }
  control_work_.emplace(asio::make_work_guard(control_io_));
  control_thread_ = std::thread([this] {
    name_this_thread("control");
    control_io_.run();
  });
}

void Server::stop_control() {
  control_work_.reset();
  control_io_.stop();
  if (control_thread_.joinable() && control_thread_.get_id() != std::this_thread::get_id()) control_thread_.join();
}

Server::~Server() {
  stop();
  if (thread_.joinable()) thread_.join();
  stop_control();
  // The other shards end on their own loops (also when the server's loop never ran to pass stop() on).
  for (std::size_t i = 1; i < shards_.size(); ++i) {
    Shard* sh = shards_[i].get();
    asio::post(sh->io, [sh] { sh->close_all(); });
    sh->join();
  }
  for (const auto& path : unix_paths_to_remove_) ::unlink(path.c_str());
}

void Server::run() {
  io_.run();
}

void Server::start_thread() {
  thread_ = std::thread([this] {
    name_this_thread("io");
    run();
  });
}

void Server::stop() {
  if (stopping_.exchange(true)) return;
  asio::post(io_, [this] {
    asio::error_code ignored;
    for (auto& a : unix_acceptors_) a->close(ignored);
    for (auto& a : tcp_acceptors_) a->close(ignored);
    watchdog_timer_.cancel();
    stop_control();  // no control request runs once stop() returns to its caller's loop
    for (std::size_t i = 1; i < shards_.size(); ++i) {
      Shard* sh = shards_[i].get();
      asio::post(sh->io, [sh] { sh->close_all(); });
    }
    shards_[0]->close_all();
    io_.stop();
  });
}

std::size_t Server::subscriber_count() const {
  std::size_t n = 0;
  for (const auto& sh : shards_) n += sh->subscribers.load();
  return n;
}

Server::Shard& Server::least_loaded_shard() {
  // A few clients stay on the server's loop (one wake-up per event, as with a single thread); past that, each
  // new client goes to the shard with the fewest.
  constexpr std::size_t kOnLoopFirst = 32;
  Shard* best = shards_[0].get();
  if (best->clients.load() < kOnLoopFirst) return *best;
  for (const auto& sh : shards_) {
    if (sh->clients.load() < best->clients.load()) best = sh.get();
  }
  return *best;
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
  open_batches();
  for (auto& sh : shards_) sh->start_thread();
  return core::ok_status();
}

// One ring per delivery thread, sized for the clients one thread may hold (larger fan-outs go in chunks).
void Server::open_batches() {
  if (!config_.io_uring) {
    spdlog::info("delivery: one send(2) per client (server.io_uring = false)");
    return;
  }
  const auto entries = static_cast<unsigned>(std::min<std::size_t>(config_.max_clients, 1024));
  for (auto& sh : shards_) {
    auto b = BatchSend::open(entries);
    if (!b) {
      spdlog::warn("delivery: {}; writing with one send(2) per client instead", b.error().message);
      for (auto& other : shards_) other->batch.reset();
      return;
    }
    sh->batch = std::move(*b);
  }
  spdlog::info("delivery: each event's writes to a thread's clients in one io_uring call ({} thread{})", shards_.size(),
               shards_.size() == 1 ? "" : "s");
}

std::uint64_t Server::batched_writes() const {
  std::uint64_t n = 0;
  for (const auto& sh : shards_) n += sh->batched_writes.load();
  return n;
}

std::uint64_t Server::batch_system_calls() const {
  std::uint64_t n = 0;
  for (const auto& sh : shards_) n += sh->batch_calls.load();
  return n;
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
      // Without it Nagle holds an event back while the previous one is unacknowledged: milliseconds at 120 Hz.
      asio::error_code nd;
      s.set_option(asio::ip::tcp::no_delay(true), nd);
      if (nd) spdlog::warn("client ({}): TCP_NODELAY: {}; its events may wait for acknowledgements", peer, nd.message());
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
  if (admitted_ >= config_.max_clients) {
    spdlog::warn("client {} ({}): refused, {} clients is the cap (server.max_clients)", id, peer, config_.max_clients);
    counted_[id] = false;
    Shard& sh = *shards_[0];
    auto session = std::make_shared<ClientSession>(sh, std::move(socket), id, transport, peer);
    sh.add(id, session);
    session->reject(v1::ERROR_TOO_MANY_CLIENTS,
                    fmt::format("this server takes at most {} clients (server.max_clients)", config_.max_clients));
    return;
  }
  counted_[id] = true;
  ++admitted_;
  clients_ = admitted_;
  spdlog::debug("client {} ({}): connected", id, peer);
  Shard& sh = least_loaded_shard();
  if (&sh.io == &io_) {
    auto session = std::make_shared<ClientSession>(sh, std::move(socket), id, transport, peer);
    sh.add(id, session);
    session->start(make_hello());
    return;
  }
  // Another shard's loop owns this client: its socket moves there by descriptor.
  asio::error_code ec;
  const auto protocol = socket.local_endpoint(ec).protocol();
  const int fd = ec ? -1 : socket.release(ec);
  if (ec || fd < 0) {
    spdlog::warn("client {} ({}): cannot hand the connection to a delivery thread: {}", id, peer, ec.message());
    counted_.erase(id);
    --admitted_;
    clients_ = admitted_;
    return;
  }
  ++sh.clients;  // counted now, so the next accept sees this shard's load
  asio::post(sh.io, [&sh, fd, protocol, id, transport, peer = std::move(peer), hello = make_hello()] {
    --sh.clients;
    ClientSession::Socket s(sh.io);
    asio::error_code aec;
    s.assign(protocol, fd, aec);
    if (aec) {
      ::close(fd);
      spdlog::warn("client {} ({}): delivery thread: {}", id, peer, aec.message());
      asio::post(sh.server().io_, [srv = &sh.server(), id] { srv->client_closed(id); });  // frees its place
      return;
    }
    auto session = std::make_shared<ClientSession>(sh, std::move(s), id, transport, peer);
    sh.add(id, session);
    session->start(hello);
  });
}

void Server::client_closed(std::uint64_t id) {
  const auto it = counted_.find(id);
  if (it == counted_.end()) return;
  if (it->second) --admitted_;
  counted_.erase(it);
  clients_ = admitted_;
}

v1::ServerMessage Server::make_hello() const {
  std::lock_guard lock(devices_mutex_);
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
  {
    std::lock_guard lock(devices_mutex_);
    for (const auto& name : device_order_) *status.add_devices() = devices_.at(name);
  }
  status.set_clients(static_cast<std::uint32_t>(clients_.load()));
  status.set_subscribers(static_cast<std::uint32_t>(subscriber_count()));
  serialized_control_.fill_status(status);
}

bool Server::has_subscribers(v1::Stream stream) const {
  return std::any_of(shards_.begin(), shards_.end(), [stream](const auto& sh) { return sh->wants(stream); });
}

void Server::post_event(std::shared_ptr<v1::ServerMessage> message, v1::Stream stream) {
  if (stopping_) return;
  auto out = make_outgoing(message, true, config_.max_message_bytes);
  if (out.frame->empty()) {  // cut its long strings to fit; an event that still does not fit is not sent
    if (!fit_to_frame_cap(*message, config_.max_message_bytes)) {
      spdlog::warn("publish: an event over {} bytes (server.max_message_bytes) was not sent", config_.max_message_bytes);
      return;
    }
    out = make_outgoing(std::move(message), true, config_.max_message_bytes);
  }
  for (const auto& sh : shards_) {
    if (!sh->wants(stream)) continue;  // a delivery thread none of whose clients wants the stream is not woken
    asio::post(sh->io, [s = sh.get(), out, stream] { s->deliver(out, stream); });
  }
}

// An event nobody subscribes to is neither copied nor serialised, and no delivery thread is woken for it.
void Server::publish(const v1::Prediction& prediction) {
  if (!has_subscribers(v1::STREAM_PREDICTIONS)) return;
  auto m = std::make_shared<v1::ServerMessage>();
  *m->mutable_prediction() = prediction;
  post_event(std::move(m), v1::STREAM_PREDICTIONS);
}

void Server::publish(const v1::FusedFrame& frame) {
  if (!has_subscribers(v1::STREAM_FUSED_FRAMES)) return;
  auto m = std::make_shared<v1::ServerMessage>();
  *m->mutable_fused_frame() = frame;
  post_event(std::move(m), v1::STREAM_FUSED_FRAMES);
}

void Server::publish(const v1::DeviceStatus& status) {
  {
    std::lock_guard lock(devices_mutex_);
    auto [it, added] = devices_.try_emplace(status.device(), status);
    if (added) device_order_.push_back(status.device());
    else it->second = status;
  }
  if (!has_subscribers(v1::STREAM_DEVICE_STATUS)) return;
  auto m = std::make_shared<v1::ServerMessage>();
  *m->mutable_device_status() = status;
  post_event(std::move(m), v1::STREAM_DEVICE_STATUS);
}

void Server::publish(const v1::SessionEvent& event) {
  if (!has_subscribers(v1::STREAM_SESSION_EVENTS)) return;
  auto m = std::make_shared<v1::ServerMessage>();
  *m->mutable_session_event() = event;
  post_event(std::move(m), v1::STREAM_SESSION_EVENTS);
}

std::string Server::status_line() const {
  return fmt::format("{} clients, {} subscribers, {} events dropped for slow clients", clients_.load(),
                     subscriber_count(), dropped_total_.load());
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
