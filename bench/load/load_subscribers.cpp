// The load tool's subscribers (see load_subscribers.hpp).
#include "load_subscribers.hpp"

#include <sys/epoll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <memory>
#include <stdexcept>

#include "graspd/v1/graspd.pb.h"
#include "prediction_scan.hpp"
#include "protocol/framing.hpp"
#include "recv_batch.hpp"

namespace graspd::bench {

namespace v1 = graspd::v1;
using core::Nanos;

namespace {

// Bytes a batched read takes from one socket: a few predictions (about 600 B each). A socket with more is read
// again on the next round, since epoll (level-triggered) reports it again.
constexpr std::size_t kBatchReadBytes = 16 * 1024;

int connect_unix(const std::string& path) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw std::runtime_error("socket: " + std::string(std::strerror(errno)));
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::strncpy(a.sun_path, path.c_str(), sizeof a.sun_path - 1);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    throw std::runtime_error("connect " + path + ": " + std::strerror(errno));
  }
  return fd;
}

}  // namespace

LoadSubscribers::LoadSubscribers(const std::string& socket_path, std::size_t count, const LoadDevices& devices,
                                 Reader reader)
    : devices_(devices), reader_(reader) {
  v1::ClientMessage m;
  m.set_request_id(1);
  m.mutable_subscribe()->add_streams(v1::STREAM_PREDICTIONS);
  m.mutable_subscribe()->set_policy(v1::QUEUE_DROP_OLDEST);
  m.mutable_subscribe()->set_queue_size(64);
  auto frame = protocol::encode_frame(m);
  if (!frame) throw std::runtime_error(frame.error().message);
  epoll_ = ::epoll_create1(EPOLL_CLOEXEC);
  for (std::size_t i = 0; i < count; ++i) {
    const int fd = connect_unix(socket_path);
    if (::write(fd, frame->data(), frame->size()) != static_cast<ssize_t>(frame->size())) {
      throw std::runtime_error("subscribe: write failed");
    }
    epoll_event ev{};
    ev.events = EPOLLIN;
    ev.data.u64 = i;
    ::epoll_ctl(epoll_, EPOLL_CTL_ADD, fd, &ev);
    fds_.push_back(fd);
  }
  latencies_.reserve(count * 4096);
  samples_.reserve(count * 4096);
}

LoadSubscribers::~LoadSubscribers() {
  stop();
  for (int fd : fds_) ::close(fd);
  if (epoll_ >= 0) ::close(epoll_);
}

void LoadSubscribers::start(Nanos count_from_ns) {
  count_from_ns_ = count_from_ns;
  stop_.store(false);
  thread_ = std::thread([this] { run(); });
}

void LoadSubscribers::stop() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
}

// The receipt time of a batch is when epoll_wait returned it: every socket in it was readable by then. Frames
// are scanned, not parsed, so the client's own work per socket stays small next to the daemon's.
void LoadSubscribers::run() {
  splitters_.assign(fds_.size(), FrameSplitter{});
  std::vector<epoll_event> events(1024);
  std::unique_ptr<RecvBatch> batch;
  std::vector<std::uint8_t> buf;
  if (reader_ == Reader::io_uring) {
    batch = std::make_unique<RecvBatch>(static_cast<unsigned>(events.size()));
    buf.resize(events.size() * kBatchReadBytes);  // one slice per event of a batch
  } else {
    buf.resize(1 << 16);
  }
  while (!stop_.load()) {
    const int n = ::epoll_wait(epoll_, events.data(), static_cast<int>(events.size()), 20);
    const Nanos received = core::monotonic_now_ns();
    if (n <= 0) continue;
    reads_ += static_cast<std::uint64_t>(n);
    if (batch) {
      for (int k = 0; k < n; ++k) {
        batch->add(fds_[events[static_cast<std::size_t>(k)].data.u64], buf.data() + k * kBatchReadBytes,
                   kBatchReadBytes);
      }
      const auto results = batch->flush();
      read_calls_ = batch->system_calls();
      for (int k = 0; k < n; ++k) {
        const auto r = results[static_cast<std::size_t>(k)];
        if (r == -EAGAIN) continue;  // nothing there after all; epoll reports it again if it comes
        consume(events[static_cast<std::size_t>(k)].data.u64, buf.data() + k * kBatchReadBytes, r, received);
      }
    } else {
      for (int k = 0; k < n; ++k) {
        const std::size_t i = events[static_cast<std::size_t>(k)].data.u64;
        const ssize_t got = ::read(fds_[i], buf.data(), buf.size());
        ++read_calls_;
        consume(i, buf.data(), got, received);
      }
    }
  }
}

bool LoadSubscribers::consume(std::size_t i, const std::uint8_t* data, long got, Nanos received) {
  if (got <= 0) {
    ::epoll_ctl(epoll_, EPOLL_CTL_DEL, fds_[i], nullptr);
    ++closed_;
    return false;
  }
  splitters_[i].feed(data, static_cast<std::size_t>(got));
  bool bad = false;
  while (auto body = splitters_[i].next(bad)) {
    const auto f = scan_server_message(*body);
    if (!f) {
      ++malformed_;
      continue;
    }
    if (!f->prediction || received < count_from_ns_) continue;
    ++predictions_;
    if (f->fallback) ++fallbacks_;
    ++zones_[f->zone < zones_.size() ? f->zone : 0];
    // The record it answers is the last one written before graspd read it (arrival_ns), or, from a server
    // without arrival_ns, before received - latency_ns (a bound: arrival is no later than that).
    const Nanos arrival_bound = f->arrival_ns > 0 ? f->arrival_ns : received - f->latency_ns;
    const Nanos written = devices_.record_written_before(arrival_bound);
    if (written == 0) {
      ++unmatched_;
      continue;
    }
    latencies_.push_back(received - written);
    samples_.push_back({received - written, f->arrival_ns > 0 ? f->arrival_ns - written : -1, f->latency_ns,
                        static_cast<std::uint32_t>(i)});
  }
  if (bad) ++malformed_;
  return true;
}

}  // namespace graspd::bench
