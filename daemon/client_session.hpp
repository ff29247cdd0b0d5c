// One client connection: reads framed ClientMessages, answers requests, and writes queued frames under the
// client's delivery policy. Lives on the server's thread only.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <asio.hpp>

#include "core/time.hpp"
#include "daemon/batch_send.hpp"
#include "daemon/config.hpp"
#include "daemon/delivery_queue.hpp"
#include "daemon/interfaces.hpp"
#include "graspd/v1/graspd.pb.h"
#include "protocol/framing.hpp"

namespace graspd::daemon {

enum class Transport { unix_socket, tcp };

// What a session needs from the server that owns it.
class SessionHost {
 public:
  virtual ~SessionHost() = default;
  virtual const Config& config() const = 0;
  virtual ControlHandler& control() = 0;
  virtual void fill_status(graspd::v1::ServerStatus& status) = 0;
  virtual void session_closed(std::uint64_t id) = 0;      // called once, after the socket is closed
  virtual void subscriptions_changed() = 0;
  virtual core::Nanos close_linger_ns() const = 0;       // how long a closing client may take to read its Error
  virtual core::Nanos partial_frame_timeout_ns() const = 0;  // how long one frame may take to arrive whole
  // Runs `job` where control requests and status are answered: the server's control thread, so that no request
  // (a tree to load, a file to open) holds up the threads that serve clients. Here: at once, on the caller.
  virtual void run_control(std::function<void()> job) { job(); }
  // How long a client may leave its replies (or a closing Error) unread before graspd gives up on it.
  virtual core::Nanos slow_client_grace_ns() const { return 30 * core::kNsPerSec; }
};

// Replies, Hello and Errors that may wait in graspd for one client before it stops reading that client's requests.
inline constexpr std::size_t kMaxRepliesWaiting = 256;

class ClientSession : public std::enable_shared_from_this<ClientSession> {
 public:
  using Socket = asio::generic::stream_protocol::socket;

  ClientSession(SessionHost& host, Socket socket, std::uint64_t id, Transport transport, std::string peer);

  void start(const graspd::v1::ServerMessage& hello);      // sends Hello, starts reading
  void reject(graspd::v1::ErrorCode code, std::string message);  // sends Error, closes (e.g. client cap)
  void deliver(const Outgoing& event, graspd::v1::Stream stream);  // if subscribed, under the policy
  void close_now();                                        // server shutdown

  // The fan-out's batched path (BatchSend): deliver_batched() queues the event and returns true when this client
  // is idle, so its write can join the batch; otherwise it does what deliver() does and returns false. For a
  // client that joined, prepare_batched() adds its write to the batch (returning the bytes, 0 for none) and,
  // after the batch is flushed, batched_written() takes the result (bytes written or -errno).
  bool deliver_batched(const Outgoing& event, graspd::v1::Stream stream);
  std::size_t prepare_batched(BatchSend& batch);
  void batched_written(std::size_t bytes, long result);

  std::uint64_t id() const { return id_; }
  bool has_subscriptions() const { return stream_mask_ != 0; }
  bool subscribed_to(int stream) const { return (stream_mask_ & (1u << stream)) != 0; }
  bool closing() const { return closing_; }
  std::uint64_t dropped_total() const { return queue_.dropped_total(); }
  const std::string& peer() const { return peer_; }

 private:
  void read_more();
  void on_read(const asio::error_code& ec, std::size_t n);
  void serve_buffered();
  bool held() const { return control_pending_ || read_paused_; }
  std::size_t replies_waiting() const { return queue_.size() - queue_.events_waiting(); }
  void run_on_control_thread(const graspd::v1::ClientMessage& request);
  void control_answered(graspd::v1::ServerMessage message);
  void pause_for_replies();
  void arm_slow_timer();
  void stop_frame_timer();
  void arm_close_timer(core::Nanos after);
  void on_eof();
  void handle(const graspd::v1::ClientMessage& request);
  void handle_subscribe(const graspd::v1::ClientMessage& request);
  void handle_authenticate(const graspd::v1::ClientMessage& request);
  void send_control(graspd::v1::ServerMessage message);
  void reply_error(std::uint64_t request_id, graspd::v1::ErrorCode code, std::string message);
  void fail(graspd::v1::ErrorCode code, std::string message);
  bool queue_event(const Outgoing& event);
  void write_more();
  std::size_t gather();
  bool written_directly(std::size_t written, std::size_t bytes, const asio::error_code& ec);
  void drop_written(std::size_t written);
  void resume_reading_if_drained();
  void on_written(const asio::error_code& ec);
  void finish();
  void start_read();
  void watch_partial_frame();
  void release();

  SessionHost& host_;
  Socket socket_;
  std::uint64_t id_;
  Transport transport_;
  std::string peer_;
  bool control_allowed_;
  protocol::FrameDecoder decoder_;
  DeliveryQueue queue_;
  std::array<std::uint8_t, 16 * 1024> read_buffer_{};
  std::vector<Outgoing> in_flight_;
  std::vector<asio::const_buffer> buffers_;
  asio::steady_timer linger_timer_;
  asio::steady_timer frame_timer_;
  asio::steady_timer slow_timer_;
  std::uint64_t frame_timer_offset_ = 0;
  std::uint64_t frame_timer_generation_ = 0;  // a wait whose generation is not the current one is stale
  std::uint64_t close_timer_generation_ = 0;
  std::uint64_t slow_timer_generation_ = 0;
  std::uint64_t write_progress_ = 0;           // write calls that took bytes
  std::uint64_t progress_at_slow_check_ = 0;
  bool frame_timer_armed_ = false;
  bool read_paused_ = false;      // too many replies unread: stop reading requests until they drain
  bool control_pending_ = false;  // a request is being answered on the control thread; the next waits for it
  bool resume_posted_ = false;
  std::uint32_t stream_mask_ = 0;
  bool writing_ = false;
  bool direct_writes_ = false;  // the socket is non-blocking: write_more tries a write before async_write
  bool reading_ = false;
  bool closing_ = false;    // no more requests or events; the queue drains, then finish()
  bool finished_ = false;   // write side shut; draining input until EOF or the linger timer
  bool released_ = false;
};

}  // namespace graspd::daemon
