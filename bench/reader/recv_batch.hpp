// RecvBatch: the load tools' reads of many ready sockets in one system call (io_uring), so that their one reader
// thread is not what sets the pace at 1000 subscribers. A read(2) per socket costs a system call each; with 1000 subscribers on the 2-vCPU VM that was most of the reader's time (bench/RESULTS.md, seventh
// session). Every receive is non-blocking (MSG_DONTWAIT), so a batch never waits on a socket.
#pragma once

#include <sys/types.h>

#include <cstddef>
#include <memory>
#include <span>
#include <string>
#include <vector>

struct io_uring;

namespace graspd::bench {

class RecvBatch {
 public:
  // Throws std::runtime_error with the kernel's reason where io_uring is missing or refused.
  explicit RecvBatch(unsigned entries);
  ~RecvBatch();
  RecvBatch(const RecvBatch&) = delete;
  RecvBatch& operator=(const RecvBatch&) = delete;

  // Queues a receive of up to `size` bytes from `fd` into `buf` (valid until flush() returns).
  void add(int fd, void* buf, std::size_t size);
  // Receives everything added; one result per add(), in order: the bytes read (0 at end of stream) or -errno.
  // Throws std::runtime_error when the ring itself fails.
  std::span<const long> flush();
  std::uint64_t system_calls() const { return system_calls_; }

 private:
  struct Recv {
    int fd;
    void* buf;
    std::size_t size;
  };
  std::unique_ptr<io_uring> ring_;
  unsigned entries_;
  std::vector<Recv> recvs_;
  std::vector<long> results_;
  std::uint64_t system_calls_ = 0;
};

}  // namespace graspd::bench
