// graspd's server: Unix and TCP listeners (or systemd-activated ones), Hello, subscriptions fanned out under each
// client's policy, control routed to a ControlHandler, limits on clients and message size, the sd_notify watchdog.
// Clients are spread over delivery shards (server.delivery_threads): each shard is an event loop with its own
// thread (the first is the server's loop) that owns its clients, so a published event is written to all of them
// by several threads at once. Control requests and status from every shard are answered one at a time on a
// control thread of their own, so that a request's work (a tree to load, a file to open) never holds up a thread
// that serves clients; each client waits for one answer before its next request is read.
#pragma once

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <asio.hpp>

#include "core/result.hpp"
#include "core/time.hpp"
#include "daemon/client_session.hpp"
#include "daemon/config.hpp"
#include "daemon/interfaces.hpp"

namespace graspd::daemon {

struct ServerOptions {
  bool socket_activation = true;                   // take $LISTEN_FDS sockets when they are ours
  core::Nanos close_linger_ns = 2 * core::kNsPerSec;  // a closing client's time to read its Error
  core::Nanos partial_frame_timeout_ns = 10 * core::kNsPerSec;  // a frame begun must be complete by then
};

class Server final : public EventSink {
 public:
  Server(Config config, ControlHandler& control, ServerOptions options = {});
  ~Server() override;
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // Opens the listeners. Errors name the path or address and the step (bind, chmod, chown, listen).
  core::Status start();
  void run();           // runs the event loop on this thread until stop()
  void start_thread();  // runs it on a thread of its own (tests, embedding)
  void stop();          // thread-safe; closes listeners and clients; run() returns
  void enable_watchdog(core::Nanos interval_ns);  // WATCHDOG=1 from the loop every interval/2

  // EventSink: thread-safe.
  void publish(const graspd::v1::Prediction& prediction) override;
  void publish(const graspd::v1::FusedFrame& frame) override;
  void publish(const graspd::v1::DeviceStatus& status) override;
  void publish(const graspd::v1::SessionEvent& event) override;

  // Thread-safe observations.
  std::size_t client_count() const { return clients_.load(); }
  std::size_t subscriber_count() const;
  // Some client, on any delivery thread, subscribes to `stream` (counted before its SubscribeReply is sent). An
  // event of a stream nobody wants is dropped by publish() before it is copied or serialised.
  bool has_subscribers(graspd::v1::Stream stream) const;
  std::size_t delivery_threads() const { return shards_.size(); }
  // Client writes that went out batched through io_uring (server.io_uring), and the system calls they took.
  std::uint64_t batched_writes() const;
  std::uint64_t batch_system_calls() const;
  std::uint64_t dropped_total() const { return dropped_total_.load(); }
  std::vector<std::string> listening_on() const;  // "unix:/run/graspd/graspd.sock", "tcp:127.0.0.1:7390"
  std::uint16_t tcp_port() const { return tcp_port_.load(); }  // the bound port (useful with port = 0)
  std::string status_line() const;                // for sd_notify STATUS=

  asio::io_context& io() { return io_; }

 private:
  class Shard;
  // Control requests and status from any shard, one at a time.
  class SerializedControl final : public ControlHandler {
   public:
    explicit SerializedControl(ControlHandler& inner) : inner_(inner) {}
    void handle(const graspd::v1::ClientMessage& request, graspd::v1::Reply& reply) override;
    void fill_status(graspd::v1::ServerStatus& status) override;

   private:
    ControlHandler& inner_;
    std::mutex mutex_;
  };

  void fill_status(graspd::v1::ServerStatus& status);  // any thread
  void client_closed(std::uint64_t id);                // on the server's loop: the client cap's bookkeeping
  Shard& least_loaded_shard();

  core::Status open_activated();
  core::Status open_unix(const UnixListenerConfig& c);
  core::Status open_tcp(const TcpListenerConfig& c);
  template <class Acceptor>
  void accept_loop(Acceptor& acceptor, Transport transport);
  void on_accept(ClientSession::Socket socket, Transport transport, std::string peer);
  graspd::v1::ServerMessage make_hello() const;
  void post_event(std::shared_ptr<graspd::v1::ServerMessage> message, graspd::v1::Stream stream);
  void watchdog_tick();
  void open_batches();
  void add_listening(std::string what);
  void stop_control();  // the control thread ends after the request it is answering

  Config config_;
  ControlHandler& control_;
  ServerOptions options_;
  asio::io_context io_;
  std::vector<std::unique_ptr<asio::local::stream_protocol::acceptor>> unix_acceptors_;
  std::vector<std::unique_ptr<asio::ip::tcp::acceptor>> tcp_acceptors_;
  std::vector<std::string> unix_paths_to_remove_;
  SerializedControl serialized_control_;
  mutable std::mutex devices_mutex_;
  std::map<std::string, graspd::v1::DeviceStatus> devices_;  // by name, under devices_mutex_
  std::vector<std::string> device_order_;
  std::uint64_t next_id_ = 1;
  std::size_t admitted_ = 0;  // sessions counted against max_clients
  std::map<std::uint64_t, bool> counted_;  // loop thread only
  std::vector<std::unique_ptr<Shard>> shards_;  // shards_[0] runs on io_; the others on their own threads
  asio::io_context control_io_{1};               // the control thread's loop: status and control requests
  std::optional<asio::executor_work_guard<asio::io_context::executor_type>> control_work_;
  std::thread control_thread_;
  asio::steady_timer watchdog_timer_;
  core::Nanos watchdog_interval_ns_ = 0;
  core::Nanos started_ns_ = 0;
  std::thread thread_;
  std::atomic<bool> stopping_{false};
  std::atomic<std::size_t> clients_{0};
  std::atomic<std::uint64_t> dropped_total_{0};
  std::atomic<std::uint16_t> tcp_port_{0};
  mutable std::mutex listening_mutex_;
  std::vector<std::string> listening_;
};

}  // namespace graspd::daemon
