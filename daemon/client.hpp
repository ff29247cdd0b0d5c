// A small blocking graspd.v1 client for tools (graspctl status/watch/session) and tests: connect by address,
// read the Hello, send requests, wait for their replies, read events; every wait bounded.
#pragma once

#include <cstdint>
#include <string>

#include "core/result.hpp"
#include "core/time.hpp"
#include "graspd/v1/graspd.pb.h"
#include "protocol/framing.hpp"

namespace graspd::daemon {

inline constexpr const char* kDefaultServerAddress = "unix:/run/graspd/graspd.sock";

class Client {
 public:
  // address: "unix:/path/to.sock", "tcp:127.0.0.1:7390", "tcp:[::1]:7390", or a bare absolute path (Unix).
  // Connects and reads the Hello (within timeout_ns). Errors name the address and the step.
  static core::Result<Client> connect(const std::string& address, core::Nanos timeout_ns = 5 * core::kNsPerSec);

  Client(Client&& other) noexcept;
  Client& operator=(Client&& other) noexcept;
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;
  ~Client();

  const graspd::v1::Hello& hello() const { return hello_; }
  const std::string& address() const { return address_; }

  core::Status send(graspd::v1::ClientMessage message);  // sets request_id when it is 0
  // Reads the next message. timeout is an error whose code is ETIMEDOUT; a closed connection is ECONNRESET.
  core::Result<graspd::v1::ServerMessage> read(core::Nanos timeout_ns);
  // Sends and waits for the Reply (or SubscribeReply) with the same request_id; events read meanwhile are
  // dropped. A fatal server Error is returned as an error with the server's message.
  core::Result<graspd::v1::ServerMessage> request(graspd::v1::ClientMessage message,
                                                  core::Nanos timeout_ns = 5 * core::kNsPerSec);

 private:
  Client(int fd, std::string address);
  int fd_ = -1;
  std::string address_;
  std::uint64_t next_request_id_ = 1;
  protocol::FrameDecoder decoder_;
  graspd::v1::Hello hello_;
};

}  // namespace graspd::daemon
