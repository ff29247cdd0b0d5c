// The load tool's subscribers (see load_subscribers.hpp).
#include "load_subscribers.hpp"

#include <sys/epoll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstring>
#include <memory>
#include <stdexcept>

#include "graspd/v1/graspd.pb.h"
#include "prediction_scan.hpp"
#include "protocol/framing.hpp"

namespace graspd::bench {

namespace v1 = graspd::v1;
using core::Nanos;

namespace {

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

LoadSubscribers::LoadSubscribers(const std::string& socket_path, std::size_t count, const LoadDevices& devices)
    : devices_(devices) {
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
  std::vector<FrameSplitter> splitters(fds_.size());
  std::vector<epoll_event> events(1024);
  std::vector<std::uint8_t> buf(1 << 16);
  while (!stop_.load()) {
    const int n = ::epoll_wait(epoll_, events.data(), static_cast<int>(events.size()), 20);
    const Nanos received = core::monotonic_now_ns();
    for (int k = 0; k < n; ++k) {
      const std::size_t i = events[static_cast<std::size_t>(k)].data.u64;
      const ssize_t got = ::read(fds_[i], buf.data(), buf.size());
      if (got <= 0) {
        ::epoll_ctl(epoll_, EPOLL_CTL_DEL, fds_[i], nullptr);
        ++closed_;
        continue;
      }
      splitters[i].feed(buf.data(), static_cast<std::size_t>(got));
      bool bad = false;
      while (auto body = splitters[i].next(bad)) {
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
    }
  }
}

}  // namespace graspd::bench
