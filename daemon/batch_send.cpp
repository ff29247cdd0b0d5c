// BatchSend: sendmsg requests for many sockets submitted to an io_uring ring at once, in chunks of its size.
#include "daemon/batch_send.hpp"

#include <liburing.h>
#include <sys/socket.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include <fmt/format.h>

namespace graspd::daemon {

core::Status submit_and_reap(io_uring& ring, std::size_t count, std::span<long> results, std::uint64_t& system_calls) {
  std::size_t reaped = 0;
  while (reaped < count) {
    // Non-blocking requests complete during submission, so the first call normally submits and reaps them all.
    const int r = io_uring_submit_and_wait(&ring, 1);
    ++system_calls;
    if (r < 0 && r != -EINTR && r != -EAGAIN && r != -EBUSY) {
      return core::make_error(fmt::format("io_uring_enter: {}", std::strerror(-r)), -r);
    }
    unsigned head = 0;
    unsigned seen = 0;
    io_uring_cqe* cqe = nullptr;
    io_uring_for_each_cqe(&ring, head, cqe) {
      results[io_uring_cqe_get_data64(cqe)] = cqe->res;
      ++seen;
    }
    io_uring_cq_advance(&ring, seen);
    reaped += seen;
  }
  return core::Ok{};
}

core::Result<std::unique_ptr<BatchSend>> BatchSend::open(unsigned entries) {
  entries = std::clamp(entries, 8u, 4096u);
  auto ring = std::make_unique<io_uring>();
  // SUBMIT_ALL (Linux 5.18): one request that fails at submission does not hold back the ones after it.
  io_uring_params params{};
  params.flags = IORING_SETUP_SUBMIT_ALL;
  int r = io_uring_queue_init_params(entries, ring.get(), &params);
  if (r == -EINVAL) {
    params = io_uring_params{};
    r = io_uring_queue_init_params(entries, ring.get(), &params);
  }
  if (r < 0) return core::make_error(fmt::format("io_uring_setup({} entries): {}", entries, std::strerror(-r)), -r);
  return std::unique_ptr<BatchSend>(new BatchSend(std::move(ring), entries));
}

BatchSend::BatchSend(std::unique_ptr<io_uring> ring, unsigned entries) : ring_(std::move(ring)), entries_(entries) {}

BatchSend::~BatchSend() { io_uring_queue_exit(ring_.get()); }

int BatchSend::ring_fd() const { return ring_->ring_fd; }

void BatchSend::add(int fd, std::span<const asio::const_buffer> buffers) {
  sends_.push_back(Send{fd, iovs_.size(), buffers.size()});
  for (const auto& b : buffers) iovs_.push_back(iovec{const_cast<void*>(b.data()), b.size()});
}

std::span<const long> BatchSend::flush() {
  const std::size_t n = sends_.size();
  results_.assign(n, -EIO);
  headers_.assign(n, msghdr{});
  for (std::size_t i = 0; i < n; ++i) {  // iovs_ no longer grows: its addresses are stable from here
    headers_[i].msg_iov = iovs_.data() + sends_[i].first_iov;
    headers_[i].msg_iovlen = sends_[i].iov_count;
  }
  for (std::size_t start = 0; start < n && !failure_; start += entries_) {
    const std::size_t count = std::min<std::size_t>(entries_, n - start);
    for (std::size_t k = 0; k < count; ++k) {
      io_uring_sqe* sqe = io_uring_get_sqe(ring_.get());  // never null: the ring is empty at each chunk's start
      io_uring_prep_sendmsg(sqe, sends_[start + k].fd, &headers_[start + k], MSG_DONTWAIT | MSG_NOSIGNAL);
      io_uring_sqe_set_data64(sqe, start + k);
    }
    if (auto st = submit_and_reap(*ring_, count, results_, system_calls_); !st) failure_ = st.error();
  }
  sends_.clear();
  iovs_.clear();
  return results_;
}

}  // namespace graspd::daemon
