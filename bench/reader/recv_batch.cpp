// RecvBatch: recv requests for many sockets submitted to an io_uring ring at once, in chunks of its size, and reaped
// as graspd's BatchSend reaps its sends.
#include "recv_batch.hpp"

#include <liburing.h>
#include <sys/socket.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "daemon/batch_send.hpp"

namespace graspd::bench {

RecvBatch::RecvBatch(unsigned entries) : ring_(std::make_unique<io_uring>()), entries_(std::clamp(entries, 8u, 4096u)) {
  const int r = io_uring_queue_init(entries_, ring_.get(), 0);
  if (r < 0) throw std::runtime_error(std::string("io_uring_setup for the reader: ") + std::strerror(-r));
}

RecvBatch::~RecvBatch() { io_uring_queue_exit(ring_.get()); }

void RecvBatch::add(int fd, void* buf, std::size_t size) { recvs_.push_back(Recv{fd, buf, size}); }

std::span<const long> RecvBatch::flush() {
  const std::size_t n = recvs_.size();
  results_.assign(n, -EIO);
  for (std::size_t start = 0; start < n; start += entries_) {
    const std::size_t count = std::min<std::size_t>(entries_, n - start);
    for (std::size_t k = 0; k < count; ++k) {
      const Recv& r = recvs_[start + k];
      io_uring_sqe* sqe = io_uring_get_sqe(ring_.get());  // never null: the ring is empty at each chunk's start
      io_uring_prep_recv(sqe, r.fd, r.buf, r.size, MSG_DONTWAIT);
      io_uring_sqe_set_data64(sqe, start + k);
    }
    if (auto st = daemon::submit_and_reap(*ring_, count, results_, system_calls_); !st) {
      recvs_.clear();
      throw std::runtime_error("reader: " + st.error().message);
    }
  }
  recvs_.clear();
  return results_;
}

}  // namespace graspd::bench
