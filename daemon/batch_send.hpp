// BatchSend: one event written to many client sockets with one system call (io_uring), for a delivery thread's
// fan-out. A send(2) per client costs a system call each; on the 2-vCPU VM graspd is measured on that was about
// 1 µs of the 2-5 µs a client's write took (bench/RESULTS.md, 2026-12-13 15:50–16:44 UTC).
//
// Every send is non-blocking (MSG_DONTWAIT): a socket that cannot take everything gives a short count or -EAGAIN,
// exactly as send(2) would, and the caller finishes the rest its usual way. A ring is used by one thread only.
#pragma once

#include <sys/socket.h>
#include <sys/uio.h>

#include <cstddef>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include <asio/buffer.hpp>

#include "core/result.hpp"

struct io_uring;

namespace graspd::daemon {

// Submits every request queued on `ring` and reaps `count` completions, each stored at results[its user data]
// (which must be < results.size()); counts the io_uring_enter calls in `system_calls`. Fails, naming
// io_uring_enter, when the ring itself fails; the completions not reaped by then keep their old results.
core::Status submit_and_reap(io_uring& ring, std::size_t count, std::span<long> results, std::uint64_t& system_calls);

class BatchSend {
 public:
  // Fails (with the kernel's reason) where io_uring is missing or refused: an old kernel, a seccomp filter
  // (SystemCallFilter= without the io_uring calls), or kernel.io_uring_disabled.
  static core::Result<std::unique_ptr<BatchSend>> open(unsigned entries);
  ~BatchSend();
  BatchSend(const BatchSend&) = delete;
  BatchSend& operator=(const BatchSend&) = delete;

  // Queues a write of `buffers` to `fd`; the buffers must stay valid until flush() returns.
  void add(int fd, std::span<const asio::const_buffer> buffers);
  std::size_t size() const { return sends_.size(); }

  // Writes everything added, in order, and returns one result per add(): the bytes written, or -errno (-EAGAIN
  // when the socket took nothing, -EPIPE or -ECONNRESET when the peer is gone). If the ring itself fails (not one
  // socket), failure() says why, and every send whose outcome is unknown reads -EIO: its client must be closed,
  // since it may have been written in part.
  std::span<const long> flush();
  const std::optional<core::Error>& failure() const { return failure_; }

  std::uint64_t system_calls() const { return system_calls_; }  // io_uring_enter calls made so far
  int ring_fd() const;  // the ring's descriptor (the tests break a ring by closing it)

 private:
  explicit BatchSend(std::unique_ptr<io_uring> ring, unsigned entries);

  struct Send {
    int fd;
    std::size_t first_iov;
    std::size_t iov_count;
  };
  std::unique_ptr<io_uring> ring_;
  unsigned entries_;
  std::vector<Send> sends_;
  std::vector<iovec> iovs_;
  std::vector<msghdr> headers_;
  std::vector<long> results_;
  std::optional<core::Error> failure_;
  std::uint64_t system_calls_ = 0;
};

}  // namespace graspd::daemon
