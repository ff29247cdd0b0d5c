// ClientSession: framing errors become Error-and-close, requests become replies, events obey the policy.
#include "daemon/client_session.hpp"

#include <algorithm>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "daemon/request_limits.hpp"

namespace graspd::daemon {

namespace v1 = graspd::v1;

namespace {

constexpr std::size_t kMaxFramesPerWrite = 64;
constexpr std::size_t kMaxBytesPerWrite = 256 * 1024;

v1::ErrorCode error_code_for(protocol::DecodeStatus status) {
  switch (status) {
    case protocol::DecodeStatus::oversize: return v1::ERROR_MESSAGE_TOO_LARGE;
    case protocol::DecodeStatus::bad_varint: return v1::ERROR_MALFORMED_FRAME;
    case protocol::DecodeStatus::parse_error: return v1::ERROR_BAD_MESSAGE;
    default: return v1::ERROR_INTERNAL;
  }
}

bool tokens_equal(const std::string& a, const std::string& b) {
  // Constant time in the length of the longer token: no early exit on the first differing byte.
  const std::size_t n = std::max(a.size(), b.size());
  unsigned diff = a.size() == b.size() ? 0u : 1u;
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned ca = i < a.size() ? static_cast<unsigned char>(a[i]) : 0u;
    const unsigned cb = i < b.size() ? static_cast<unsigned char>(b[i]) : 0u;
    diff |= ca ^ cb;
  }
  return diff == 0;
}

v1::DeliveryPolicy to_wire(QueuePolicy p) {
  switch (p) {
    case QueuePolicy::latest_only: return v1::LATEST_ONLY;
    case QueuePolicy::queue_drop_oldest: return v1::QUEUE_DROP_OLDEST;
    case QueuePolicy::disconnect_when_slow: return v1::DISCONNECT_WHEN_SLOW;
  }
  return v1::QUEUE_DROP_OLDEST;
}

}  // namespace

ClientSession::ClientSession(SessionHost& host, Socket socket, std::uint64_t id, Transport transport, std::string peer)
    : host_(host),
      socket_(std::move(socket)),
      id_(id),
      transport_(transport),
      peer_(std::move(peer)),
      control_allowed_(transport == Transport::unix_socket),
      decoder_(host.config().max_message_bytes),
      queue_(to_wire(host.config().queue.policy), host.config().queue.size, host.config().max_message_bytes),
      linger_timer_(socket_.get_executor()),
      frame_timer_(socket_.get_executor()),
      slow_timer_(socket_.get_executor()) {}

void ClientSession::start(const v1::ServerMessage& hello) {
  asio::error_code ec;
  socket_.non_blocking(true, ec);  // write_more writes directly; reads stay asynchronous
  direct_writes_ = !ec;
  if (ec) spdlog::debug("client {} ({}): socket stays blocking, every write is asynchronous: {}", id_, peer_, ec.message());
  auto m = hello;
  m.mutable_hello()->set_control_allowed(control_allowed_);
  // A token is required only where one exists: without it there is no control over TCP at all.
  m.mutable_hello()->set_token_required(transport_ == Transport::tcp && !host_.config().token.empty());
  send_control(std::move(m));
  read_more();
}

void ClientSession::reject(v1::ErrorCode code, std::string message) { fail(code, std::move(message)); }

void ClientSession::read_more() {
  if (closing_ || reading_) return;
  start_read();
}

void ClientSession::start_read() {
  reading_ = true;
  socket_.async_read_some(asio::buffer(read_buffer_),
                          [self = shared_from_this()](const asio::error_code& ec, std::size_t n) { self->on_read(ec, n); });
}

void ClientSession::on_read(const asio::error_code& ec, std::size_t n) {
  reading_ = false;
  if (released_) return;
  if (finished_) {  // draining after our side is shut: discard until the peer closes
    if (ec) return release();
    return start_read();
  }
  if (closing_) return;  // an Error is on its way out; finish() resumes reading to drain
  if (ec) {
    if (ec == asio::error::eof) return on_eof();
    spdlog::debug("client {} ({}): read: {}", id_, peer_, ec.message());
    return release();
  }
  decoder_.feed(read_buffer_.data(), n);
  serve_buffered();
}

// Handles the whole frames read so far, one at a time, then reads on. It stops (the rest stays in the decoder,
// further requests in the socket) while a request is answered on the control thread and while too many replies
// wait for the client; the partial-frame timer does not run then, since graspd, not the client, stopped reading.
void ClientSession::serve_buffered() {
  v1::ClientMessage request;
  while (!held()) {
    const auto r = decoder_.next(request);
    if (r.status == protocol::DecodeStatus::need_more) break;
    if (r.status != protocol::DecodeStatus::frame) {
      spdlog::info("client {} ({}): {}; closing", id_, peer_, r.message());
      return fail(error_code_for(r.status), r.message());
    }
    handle(request);
    if (closing_) return;
    if (replies_waiting() > kMaxRepliesWaiting) pause_for_replies();
  }
  if (held()) return stop_frame_timer();
  watch_partial_frame();
  read_more();
}

void ClientSession::pause_for_replies() {
  read_paused_ = true;  // resume_reading_if_drained() reads on
  progress_at_slow_check_ = write_progress_;
  arm_slow_timer();
}

// A client whose replies stay unread (not one byte of them taken) for the grace period is a slow consumer.
void ClientSession::arm_slow_timer() {
  const auto generation = ++slow_timer_generation_;
  slow_timer_.expires_after(std::chrono::nanoseconds(host_.slow_client_grace_ns()));
  slow_timer_.async_wait([self = shared_from_this(), generation](const asio::error_code& ec) {
    if (ec || generation != self->slow_timer_generation_ || !self->read_paused_ || self->closing_) return;
    if (self->write_progress_ != self->progress_at_slow_check_) {
      self->progress_at_slow_check_ = self->write_progress_;
      return self->arm_slow_timer();
    }
    spdlog::info("client {} ({}): {} replies unread for {} ms; closing (SLOW_CONSUMER)", self->id_, self->peer_,
                 self->replies_waiting(), self->host_.slow_client_grace_ns() / core::kNsPerMs);
    self->fail(v1::ERROR_SLOW_CONSUMER,
               fmt::format("more than {} replies waited and none was read for {} ms (server.slow_client_grace_ms): "
                           "read the replies to the requests you send",
                           kMaxRepliesWaiting, self->host_.slow_client_grace_ns() / core::kNsPerMs));
  });
}

void ClientSession::stop_frame_timer() {
  if (!frame_timer_armed_) return;
  frame_timer_armed_ = false;
  ++frame_timer_generation_;
  frame_timer_.cancel();
}

void ClientSession::watch_partial_frame() {
  // A frame that was begun must arrive whole within the timeout (a stalled sender cannot hold a slot forever).
  if (!decoder_.mid_frame() || frame_timer_armed_ || host_.partial_frame_timeout_ns() <= 0) return;
  frame_timer_armed_ = true;
  const auto generation = ++frame_timer_generation_;
  frame_timer_offset_ = decoder_.consumed();
  frame_timer_.expires_after(std::chrono::nanoseconds(host_.partial_frame_timeout_ns()));
  frame_timer_.async_wait([self = shared_from_this(), generation](const asio::error_code& ec) {
    if (generation != self->frame_timer_generation_) return;  // stopped or armed again since
    self->frame_timer_armed_ = false;
    if (ec || self->closing_ || !self->decoder_.mid_frame() || self->held()) return;
    if (self->decoder_.consumed() != self->frame_timer_offset_) return self->watch_partial_frame();
    self->fail(v1::ERROR_MALFORMED_FRAME,
               fmt::format("frame at byte {}: incomplete after {} ms ({} bytes arrived)", self->frame_timer_offset_,
                           self->host_.partial_frame_timeout_ns() / core::kNsPerMs, self->decoder_.buffered()));
  });
}

void ClientSession::on_eof() {
  if (decoder_.mid_frame()) {
    const auto pending = decoder_.pending_frame_bytes();
    return fail(v1::ERROR_MALFORMED_FRAME,
                pending > 0 ? fmt::format("frame at byte {}: stream ended after {} of its {} bytes (with prefix)",
                                          decoder_.consumed(), decoder_.buffered(), pending)
                            : fmt::format("frame at byte {}: stream ended inside the length prefix", decoder_.consumed()));
  }
  closing_ = true;  // the client is done sending; flush what it is owed, then close
  queue_.clear_events();
  write_more();
}

void ClientSession::handle(const v1::ClientMessage& request) {
  using C = v1::ClientMessage;
  const auto problem = request_problem(request);  // every field within its cap, before any work
  switch (request.body_case()) {
    case C::kSubscribe:
      if (problem) return reply_error(request.request_id(), v1::ERROR_INVALID_ARGUMENT, *problem);
      return handle_subscribe(request);
    case C::kAuthenticate:
      if (problem) return reply_error(request.request_id(), v1::ERROR_INVALID_ARGUMENT, *problem);
      return handle_authenticate(request);
    case C::kGetStatus: return run_on_control_thread(request);
    case C::BODY_NOT_SET:
      return fail(v1::ERROR_UNKNOWN_MESSAGE,
                  fmt::format("frame at byte {}: a ClientMessage with no request this server knows (protocol {})",
                              decoder_.consumed(), protocol::kProtocolVersion));
    default: break;
  }
  if (!control_allowed_) {
    return reply_error(request.request_id(), v1::ERROR_UNAUTHORIZED,
                       host_.config().token.empty()
                           ? "control over TCP is off on this server (no token configured); use the Unix socket"
                           : "control over TCP needs Authenticate with the server's token first");
  }
  if (problem) return reply_error(request.request_id(), v1::ERROR_INVALID_ARGUMENT, *problem);
  run_on_control_thread(request);
}

// Status and control are answered on the control thread; this client's next request waits for the answer, so
// its replies keep their order and one client has at most one request in work.
void ClientSession::run_on_control_thread(const v1::ClientMessage& request) {
  control_pending_ = true;
  auto job = [self = shared_from_this(), request = std::make_shared<const v1::ClientMessage>(request),
              executor = socket_.get_executor()] {
    auto m = std::make_shared<v1::ServerMessage>();
    auto* reply = m->mutable_reply();
    reply->set_request_id(request->request_id());
    if (request->has_get_status()) {
      self->host_.fill_status(*reply->mutable_status());
      reply->set_ok(true);
    } else {
      self->host_.control().handle(*request, *reply);
      if (reply->result_case() == v1::Reply::RESULT_NOT_SET) reply->set_ok(true);
    }
    asio::post(executor, [self, m] { self->control_answered(std::move(*m)); });
  };
  host_.run_control(std::move(job));
}

void ClientSession::control_answered(v1::ServerMessage message) {
  control_pending_ = false;
  if (released_ || finished_) return;
  send_control(std::move(message));
  if (!closing_) serve_buffered();
}

void ClientSession::handle_subscribe(const v1::ClientMessage& request) {
  const auto& s = request.subscribe();
  std::uint32_t mask = 0;
  for (int i = 0; i < s.streams_size(); ++i) {
    const int stream = s.streams(i);
    if (stream < v1::STREAM_PREDICTIONS || stream > v1::STREAM_SESSION_EVENTS) {
      return reply_error(request.request_id(), v1::ERROR_INVALID_ARGUMENT,
                         fmt::format("subscribe.streams[{}]: {} is not a stream this server has", i, stream));
    }
    mask |= 1u << stream;
  }
  const auto& qc = host_.config().queue;
  auto policy = s.policy() == v1::DELIVERY_POLICY_UNSPECIFIED ? to_wire(qc.policy) : s.policy();
  if (!v1::DeliveryPolicy_IsValid(policy)) {
    return reply_error(request.request_id(), v1::ERROR_INVALID_ARGUMENT,
                       fmt::format("subscribe.policy: {} is not a delivery policy", static_cast<int>(policy)));
  }
  const std::size_t size = std::min<std::size_t>(s.queue_size() == 0 ? qc.size : s.queue_size(), qc.max_size);
  queue_.reconfigure(policy, size);
  stream_mask_ = mask;
  v1::ServerMessage m;
  auto* r = m.mutable_subscribe_reply();
  for (int stream = v1::STREAM_PREDICTIONS; stream <= v1::STREAM_SESSION_EVENTS; ++stream) {
    if (mask & (1u << stream)) r->add_streams(static_cast<v1::Stream>(stream));
  }
  r->set_policy(queue_.policy());
  r->set_queue_size(static_cast<std::uint32_t>(queue_.capacity()));
  r->set_request_id(request.request_id());
  // Counted before the reply leaves: the server skips a stream nobody subscribes to, and every event published
  // after the client has its reply must reach it.
  host_.subscriptions_changed();
  send_control(std::move(m));
}

void ClientSession::handle_authenticate(const v1::ClientMessage& request) {
  if (transport_ == Transport::unix_socket) {
    v1::ServerMessage m;
    m.mutable_reply()->set_request_id(request.request_id());
    m.mutable_reply()->set_ok(true);
    return send_control(std::move(m));
  }
  const auto& token = host_.config().token;
  if (token.empty()) {
    return reply_error(request.request_id(), v1::ERROR_UNAUTHORIZED,
                       "control over TCP is off on this server (no token configured)");
  }
  if (!tokens_equal(request.authenticate().token(), token)) {
    spdlog::warn("client {} ({}): wrong token; closing", id_, peer_);
    return fail(v1::ERROR_UNAUTHORIZED, "authenticate.token: wrong token");
  }
  control_allowed_ = true;
  v1::ServerMessage m;
  m.mutable_reply()->set_request_id(request.request_id());
  m.mutable_reply()->set_ok(true);
  send_control(std::move(m));
}

void ClientSession::reply_error(std::uint64_t request_id, v1::ErrorCode code, std::string message) {
  v1::ServerMessage m;
  m.mutable_reply()->set_request_id(request_id);
  m.mutable_reply()->mutable_error()->set_code(code);
  m.mutable_reply()->mutable_error()->set_message(std::move(message));
  send_control(std::move(m));
}

void ClientSession::send_control(v1::ServerMessage message) {
  if (released_) return;
  if (!fit_to_frame_cap(message, host_.config().max_message_bytes)) {
    spdlog::warn("client {} ({}): a message over {} bytes (server.max_message_bytes) was not sent", id_, peer_,
                 host_.config().max_message_bytes);
  }
  queue_.push_control(make_outgoing(std::make_shared<const v1::ServerMessage>(std::move(message)), false,
                                    host_.config().max_message_bytes));
  write_more();
}

void ClientSession::deliver(const Outgoing& event, v1::Stream stream) {
  if (closing_ || (stream_mask_ & (1u << stream)) == 0) return;
  if (queue_event(event)) write_more();
}

// False when the event overflowed a DISCONNECT_WHEN_SLOW queue and the session is now closing.
bool ClientSession::queue_event(const Outgoing& event) {
  if (queue_.push_event(event) != DeliveryQueue::Push::overflow) return true;
  spdlog::info("client {} ({}): more than {} events waiting; disconnecting (DISCONNECT_WHEN_SLOW)", id_, peer_,
               queue_.capacity());
  fail(v1::ERROR_SLOW_CONSUMER,
       fmt::format("more than {} events waited for this client (DISCONNECT_WHEN_SLOW)", queue_.capacity()));
  return false;
}

void ClientSession::fail(v1::ErrorCode code, std::string message) {
  if (closing_ || released_) return;
  closing_ = true;
  queue_.clear_events();
  if (stream_mask_ != 0) host_.subscriptions_changed();  // a closing client is no subscriber
  v1::ServerMessage m;
  m.mutable_error()->set_code(code);
  m.mutable_error()->set_message(std::move(message));
  fit_to_frame_cap(m, host_.config().max_message_bytes);
  queue_.push_control(make_outgoing(std::make_shared<const v1::ServerMessage>(std::move(m)), false,
                                    host_.config().max_message_bytes));
  // A client that is not reading (its socket full) has the grace period to come back and read up to its Error;
  // once the Error is written, finish() gives it the linger time to read it.
  arm_close_timer(std::max(host_.slow_client_grace_ns(), host_.close_linger_ns()));
  write_more();
}

void ClientSession::arm_close_timer(core::Nanos after) {
  const auto generation = ++close_timer_generation_;
  linger_timer_.expires_after(std::chrono::nanoseconds(after));
  linger_timer_.async_wait([self = shared_from_this(), generation](const asio::error_code& ec) {
    if (!ec && generation == self->close_timer_generation_) self->release();
  });
}

// Writes what is queued. The socket is non-blocking, so a write that the socket takes whole (nearly always) is
// done here and then, with no completion handler posted for it; only what it does not take waits for async_write.
void ClientSession::write_more() {
  while (!writing_ && !released_ && !finished_) {
    const std::size_t bytes = gather();
    if (bytes == 0) return;
    asio::error_code ec;
    const std::size_t written = direct_writes_ ? socket_.write_some(buffers_, ec) : 0;
    if (!written_directly(written, bytes, ec)) return;
  }
}

// Moves queued frames into in_flight_ and buffers_ for one write; 0 when there is nothing to write now (and
// finish() has run if the session was closing with nothing left).
std::size_t ClientSession::gather() {
  for (;;) {
    if (queue_.empty()) {
      if (closing_) finish();
      return 0;
    }
    in_flight_.clear();
    buffers_.clear();
    std::size_t bytes = 0;
    while (!queue_.empty() && in_flight_.size() < kMaxFramesPerWrite && bytes < kMaxBytesPerWrite) {
      auto o = queue_.pop();
      if (!o.frame || o.frame->empty()) continue;  // over the cap: never sent
      bytes += o.frame->size();
      in_flight_.push_back(std::move(o));
    }
    if (in_flight_.empty()) continue;
    for (const auto& o : in_flight_) buffers_.emplace_back(asio::buffer(*o.frame));
    return bytes;
  }
}

// After a non-blocking write of `bytes` gathered ones took `written`: true when all went and the caller may
// write more now; otherwise the rest waits for async_write (or the error closes the session).
bool ClientSession::written_directly(std::size_t written, std::size_t bytes, const asio::error_code& ec) {
  if (ec && ec != asio::error::would_block && ec != asio::error::try_again) {
    on_written(ec);
    return false;
  }
  if (written > 0) ++write_progress_;
  if (written < bytes) {
    drop_written(written);
    writing_ = true;
    asio::async_write(socket_, buffers_,
                      [self = shared_from_this()](const asio::error_code& e, std::size_t) { self->on_written(e); });
    return false;
  }
  in_flight_.clear();
  resume_reading_if_drained();
  return true;
}

bool ClientSession::deliver_batched(const Outgoing& event, v1::Stream stream) {
  if (closing_ || (stream_mask_ & (1u << stream)) == 0) return false;
  if (!direct_writes_ || writing_ || released_ || finished_ || !queue_.empty()) {
    deliver(event, stream);
    return false;
  }
  return queue_event(event);
}

std::size_t ClientSession::prepare_batched(BatchSend& batch) {
  const std::size_t bytes = gather();
  if (bytes > 0) batch.add(socket_.native_handle(), buffers_);
  return bytes;
}

void ClientSession::batched_written(std::size_t bytes, long result) {
  if (released_) return;
  asio::error_code ec;
  if (result < 0) ec = asio::error_code(static_cast<int>(-result), asio::system_category());
  if (written_directly(result < 0 ? 0 : static_cast<std::size_t>(result), bytes, ec)) write_more();
}

// Leaves in buffers_ only what the first `written` bytes did not cover (in_flight_ keeps the frames alive).
void ClientSession::drop_written(std::size_t written) {
  std::size_t whole = 0;
  while (whole < buffers_.size() && written >= buffers_[whole].size()) written -= buffers_[whole++].size();
  buffers_.erase(buffers_.begin(), buffers_.begin() + static_cast<std::ptrdiff_t>(whole));
  if (!buffers_.empty()) buffers_.front() += written;
}

// Reading resumes from a posted handler: this runs inside a write, and handling requests writes too.
void ClientSession::resume_reading_if_drained() {
  if (!read_paused_ || replies_waiting() > kMaxRepliesWaiting / 2) return;
  read_paused_ = false;
  ++slow_timer_generation_;
  slow_timer_.cancel();
  if (resume_posted_) return;
  resume_posted_ = true;
  asio::post(socket_.get_executor(), [self = shared_from_this()] {
    self->resume_posted_ = false;
    if (!self->closing_ && !self->released_) self->serve_buffered();
  });
}

void ClientSession::on_written(const asio::error_code& ec) {
  writing_ = false;
  in_flight_.clear();
  if (released_) return;
  if (ec) {
    spdlog::debug("client {} ({}): write: {}", id_, peer_, ec.message());
    return release();
  }
  ++write_progress_;
  resume_reading_if_drained();
  write_more();
}

void ClientSession::finish() {
  // Everything owed is written: shut our side, then read until the peer closes, so unread input does not turn
  // the close into a reset that could destroy the Error before the client reads it.
  finished_ = true;
  asio::error_code ignored;
  socket_.shutdown(asio::socket_base::shutdown_send, ignored);
  arm_close_timer(host_.close_linger_ns());
  if (!reading_) start_read();
}

void ClientSession::close_now() { release(); }

void ClientSession::release() {
  if (released_) return;
  released_ = true;
  closing_ = true;
  asio::error_code ignored;
  linger_timer_.cancel();
  frame_timer_.cancel();
  slow_timer_.cancel();
  socket_.close(ignored);
  host_.session_closed(id_);
}

}  // namespace graspd::daemon
