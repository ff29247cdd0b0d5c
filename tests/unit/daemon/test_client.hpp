// A blocking graspd.v1 test client over Unix or TCP sockets, with every read bounded by a deadline.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

#include "graspd/v1/graspd.pb.h"
#include "protocol/framing.hpp"

namespace graspd::daemon::testing {

enum class ReadStatus { message, eof, timeout, error };

class TestClient {
 public:
  static TestClient unix_socket(const std::string& path, int receive_buffer_bytes = 0);
  static TestClient tcp(std::uint16_t port);
  TestClient(TestClient&& other) noexcept;
  TestClient& operator=(TestClient&&) = delete;
  ~TestClient();

  bool connected() const { return fd_ >= 0; }
  bool send_raw(const std::string& bytes);
  bool send(const graspd::v1::ClientMessage& message);
  void shutdown_write();
  ReadStatus read(graspd::v1::ServerMessage& out, std::chrono::milliseconds timeout = std::chrono::seconds(5));
  // Reads until a message that is not an event (reply, subscribe_reply, hello, error), skipping events.
  ReadStatus read_non_event(graspd::v1::ServerMessage& out, std::chrono::milliseconds timeout = std::chrono::seconds(5));
  int fd() const { return fd_; }

  // Reads whatever is already buffered in the kernel without blocking; returns false if the socket is closed.
  protocol::FrameDecoder& decoder() { return decoder_; }

 private:
  explicit TestClient(int fd) : fd_(fd) {}
  int fd_ = -1;
  protocol::FrameDecoder decoder_;
};

graspd::v1::ClientMessage subscribe(std::initializer_list<graspd::v1::Stream> streams, graspd::v1::DeliveryPolicy policy,
                                    std::uint32_t queue_size, std::uint64_t request_id = 1);

}  // namespace graspd::daemon::testing
