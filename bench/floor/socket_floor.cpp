// graspd_socket_floor: the latency floor of graspd's path on this machine, with graspd's work taken out. The
// same hops a prediction makes, each doing nothing but pass the event on: a writer puts a glove-sized record on a
// pty; a reader thread reads the slave (as the glove driver does) and hands the event to a fan-out thread over an
// eventfd-woken queue (as asio::post does); the fan-out thread sends one prediction-sized frame to each of N Unix
// stream sockets (one send(2) each, or with --fan-out io_uring all of them in one io_uring call, as graspd's
// delivery does with server.io_uring); one epoll client reads them all, with a read(2) each or one io_uring call
// (--reader, as graspd_load's subscribers do). What it reports is what graspd_load would measure for a daemon
// that took no time at all.
// Built only with -DGRASPD_BENCH=ON; bounded in time and in events; never part of ctest.
#include <fcntl.h>
#include <poll.h>
#include <sys/resource.h>
#include <sys/epoll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <iostream>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include <asio/buffer.hpp>
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "core/time.hpp"
#include "daemon/batch_send.hpp"
#include "drivers/transport/pty.hpp"
#include "graspd/v1/graspd.pb.h"
#include "protocol/framing.hpp"
#include "recv_batch.hpp"

namespace {

using graspd::core::Nanos;
using graspd::core::monotonic_now_ns;

constexpr std::size_t kRecordBytes = 24;  // a CyberGlove III record with timestamp and status, 22 sensors

struct Args {
  std::vector<std::size_t> subscribers{1, 100, 1000};
  double seconds = 8.0;
  std::uint64_t max_events = 500;
  double rate_hz = 120.0;
  std::size_t frame_bytes = 0;  // 0: the size of a framed Prediction with two 22-angle handshapes
  std::string fan_out = "send";  // send: one send(2) per subscriber; io_uring: one batch (graspd's BatchSend)
  std::string reader = "io_uring";  // the client: read = one read(2) per ready socket, io_uring = one RecvBatch
};

// Times of one event, by sequence number (written once by each stage, read by the client after the run).
struct EventTimes {
  std::atomic<Nanos> written{0}, read{0}, fan_start{0}, fan_end{0};
};

// The size graspd sends for one prediction from a tree without keypoints.
std::size_t prediction_frame_bytes() {
  graspd::v1::ServerMessage m;
  auto* p = m.mutable_prediction();
  p->set_t_ns(1'000'000'000'000);
  p->set_sequence(123456);
  p->mutable_tag()->set_clip("S01-a30-t04-c00001");
  p->mutable_tag()->set_frame(120);
  p->set_zone(graspd::v1::ZONE_NEAR);
  p->set_distance(0.123);
  for (int i = 0; i < 22; ++i) {
    p->mutable_chosen()->add_angles_rad(0.1 * i);
    p->mutable_blended()->add_angles_rad(0.1 * i + 0.01);
  }
  p->set_cf(0.42);
  p->set_latency_ns(90'000);
  p->set_tree_version("0123456789abcdef");
  p->set_arrival_ns(1'000'000'000'000);
  auto frame = graspd::protocol::encode_frame(m);
  if (!frame) throw std::runtime_error(frame.error().message);
  return frame->size();
}

double percentile_ms(std::vector<Nanos> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
  return static_cast<double>(v[i]) / 1e6;
}

std::string p50_p99(const std::vector<Nanos>& v) {
  return fmt::format("{:.3f}/{:.3f}", percentile_ms(v, 0.5), percentile_ms(v, 0.99));
}

class FloorRun {
 public:
  FloorRun(const Args& a, std::size_t n) : args_(a), n_(n), times_(a.max_events) {
    auto pty = graspd::drivers::transport::PtyPair::open();
    if (!pty) throw std::runtime_error("pty: " + pty.error().message);
    pty_ = std::move(*pty);
    slave_ = ::open(pty_->slave_path().c_str(), O_RDWR | O_NOCTTY | O_CLOEXEC);
    if (slave_ < 0) throw std::runtime_error("open " + pty_->slave_path() + ": " + std::strerror(errno));
    wake_ = ::eventfd(0, EFD_CLOEXEC);
    epoll_ = ::epoll_create1(EPOLL_CLOEXEC);
    for (std::size_t i = 0; i < n; ++i) {
      int sv[2];
      if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0) {
        throw std::runtime_error(fmt::format("socketpair {} of {}: {} (raise the open-file limit)", i + 1, n,
                                             std::strerror(errno)));
      }
      server_fds_.push_back(sv[0]);
      client_fds_.push_back(sv[1]);
      epoll_event ev{};
      ev.events = EPOLLIN;
      ev.data.u64 = i;
      ::epoll_ctl(epoll_, EPOLL_CTL_ADD, sv[1], &ev);
    }
  }
  ~FloorRun() {
    for (int fd : server_fds_) ::close(fd);
    for (int fd : client_fds_) ::close(fd);
    for (int fd : {slave_, wake_, epoll_}) {
      if (fd >= 0) ::close(fd);
    }
  }

  void run() {
    std::thread client([this] { client_loop(); });
    std::thread fan([this] { fan_out_loop(); });
    std::thread relay([this] { relay_loop(); });
    writer_loop();  // returns after the last event or the time limit
    // Let the last event through, then stop every stage (each waits at most 20 ms at a time).
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    stop_.store(true);
    relay.join();
    fan.join();
    client.join();
  }

  void report() const {
    std::vector<Nanos> total, pty, handoff, loop, delivery;
    // The first tenth of the events (at most half a second) warms the threads and the sockets up.
    const std::uint64_t warm = std::min<std::uint64_t>(events_ / 10, static_cast<std::uint64_t>(args_.rate_hz / 2));
    for (const auto& [seq, received] : receipts_) {
      if (seq < warm) continue;
      const EventTimes& t = times_[seq];
      total.push_back(received - t.written.load());
      delivery.push_back(received - t.fan_start.load());
    }
    for (std::uint64_t s = warm; s < events_; ++s) {
      const EventTimes& t = times_[s];
      if (t.fan_end.load() == 0) continue;
      pty.push_back(t.read.load() - t.written.load());
      handoff.push_back(t.fan_start.load() - t.read.load());
      loop.push_back(t.fan_end.load() - t.fan_start.load());
    }
    const std::uint64_t expected = (events_ - warm) * n_;
    std::cout << fmt::format("N={:<5} received {:>7} of {:>7}  p50 {:.3f} ms  p99 {:.3f} ms  max {:.3f} ms\n", n_,
                             total.size(), expected, percentile_ms(total, 0.5), percentile_ms(total, 0.99),
                             percentile_ms(total, 1.0));
    std::cout << fmt::format("        p50/p99 ms: pty {}, hand-off {}, fan-out loop {} ({:.2f} us a socket at p50), "
                             "sent -> received {}\n",
                             p50_p99(pty), p50_p99(handoff), p50_p99(loop),
                             percentile_ms(loop, 0.5) * 1e3 / static_cast<double>(n_), p50_p99(delivery));
  }

 private:
  // The device: one record every 1/rate s on the pty master, stamped just before the write (as graspd_load).
  void writer_loop() {
    const Nanos period = static_cast<Nanos>(1e9 / args_.rate_hz);
    const Nanos t0 = monotonic_now_ns() + 20 * graspd::core::kNsPerMs;
    const Nanos end = t0 + static_cast<Nanos>(args_.seconds * 1e9);
    std::array<std::uint8_t, kRecordBytes> record{};
    for (std::uint64_t seq = 0; seq < args_.max_events; ++seq) {
      const Nanos due = t0 + static_cast<Nanos>(seq) * period;
      if (due > end) break;
      const timespec ts{static_cast<time_t>(due / 1'000'000'000), static_cast<long>(due % 1'000'000'000)};
      ::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
      std::memcpy(record.data(), &seq, sizeof seq);
      times_[seq].written.store(monotonic_now_ns());
      if (pty_->write_all(record).status != graspd::drivers::transport::IoStatus::ok) {
        throw std::runtime_error("pty write failed");
      }
      events_ = seq + 1;
    }
  }

  // The glove driver's thread: whole records off the slave, each handed on at once.
  void relay_loop() {
    std::vector<std::uint8_t> pending;
    std::array<std::uint8_t, 4096> buf{};
    while (!stop_.load()) {
      pollfd p{slave_, POLLIN, 0};
      if (::poll(&p, 1, 20) <= 0) continue;
      const ssize_t got = ::read(slave_, buf.data(), buf.size());
      if (got <= 0) continue;
      const Nanos now = monotonic_now_ns();
      pending.insert(pending.end(), buf.begin(), buf.begin() + got);
      while (pending.size() >= kRecordBytes) {
        std::uint64_t seq = 0;
        std::memcpy(&seq, pending.data(), sizeof seq);
        pending.erase(pending.begin(), pending.begin() + kRecordBytes);
        if (seq >= times_.size()) continue;
        times_[seq].read.store(now);
        {
          std::lock_guard lock(mutex_);
          queue_.push_back(seq);
        }
        const std::uint64_t one = 1;
        (void)::write(wake_, &one, sizeof one);
      }
    }
  }

  // The delivery thread: one send(2) of the frame to each socket, in order.
  void fan_out_loop() {
    std::vector<std::uint8_t> frame(args_.frame_bytes, 0x5a);
    std::deque<std::uint64_t> batch;
    std::unique_ptr<graspd::daemon::BatchSend> ring;
    if (args_.fan_out == "io_uring") {
      auto r = graspd::daemon::BatchSend::open(static_cast<unsigned>(std::min<std::size_t>(n_, 1024)));
      if (!r) {
        std::cerr << "graspd_socket_floor: " << r.error().message << "\n";
        std::exit(1);
      }
      ring = std::move(*r);
    }
    const std::array<asio::const_buffer, 1> one{asio::buffer(frame)};
    while (!stop_.load()) {
      pollfd p{wake_, POLLIN, 0};
      if (::poll(&p, 1, 20) <= 0) continue;
      std::uint64_t count = 0;
      (void)::read(wake_, &count, sizeof count);
      {
        std::lock_guard lock(mutex_);
        batch.swap(queue_);
      }
      for (const std::uint64_t seq : batch) {
        times_[seq].fan_start.store(monotonic_now_ns());
        std::memcpy(frame.data(), &seq, sizeof seq);
        if (ring) {
          for (int fd : server_fds_) ring->add(fd, one);
          (void)ring->flush();
        } else {
          for (int fd : server_fds_) (void)::send(fd, frame.data(), frame.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
        }
        times_[seq].fan_end.store(monotonic_now_ns());
      }
      batch.clear();
    }
  }

  // graspd_load's client: one epoll thread, a batch stamped when epoll_wait returns it, its sockets read with
  // one read(2) each or in one io_uring call (--reader).
  void client_loop() {
    std::vector<std::vector<std::uint8_t>> partial(n_);
    std::vector<epoll_event> events(1024);
    constexpr std::size_t kSlice = 16 * 1024;
    std::unique_ptr<graspd::bench::RecvBatch> batch;
    if (args_.reader == "io_uring") batch = std::make_unique<graspd::bench::RecvBatch>(1024);
    std::vector<std::uint8_t> buf(batch ? events.size() * kSlice : (1 << 16));
    while (!stop_.load()) {
      const int k = ::epoll_wait(epoll_, events.data(), static_cast<int>(events.size()), 20);
      const Nanos received = monotonic_now_ns();
      if (k <= 0) continue;
      if (batch) {
        for (int e = 0; e < k; ++e) {
          batch->add(client_fds_[events[static_cast<std::size_t>(e)].data.u64], buf.data() + e * kSlice, kSlice);
        }
        const auto results = batch->flush();
        for (int e = 0; e < k; ++e) {
          take(events[static_cast<std::size_t>(e)].data.u64, partial, buf.data() + e * kSlice,
               results[static_cast<std::size_t>(e)], received);
        }
      } else {
        for (int e = 0; e < k; ++e) {
          const std::size_t i = events[static_cast<std::size_t>(e)].data.u64;
          take(i, partial, buf.data(), ::read(client_fds_[i], buf.data(), buf.size()), received);
        }
      }
    }
  }

  // One socket's bytes: every whole frame in them is a receipt of its event at `received`.
  void take(std::size_t i, std::vector<std::vector<std::uint8_t>>& partial, const std::uint8_t* data, long got,
            Nanos received) {
    if (got <= 0) return;
    const std::size_t fb = args_.frame_bytes;
    auto& p = partial[i];
    p.insert(p.end(), data, data + got);
    std::size_t at = 0;
    for (; p.size() - at >= fb; at += fb) {
      std::uint64_t seq = 0;
      std::memcpy(&seq, p.data() + at, sizeof seq);
      if (seq < times_.size()) receipts_.emplace_back(seq, received);
    }
    p.erase(p.begin(), p.begin() + static_cast<std::ptrdiff_t>(at));
  }

  const Args& args_;
  std::size_t n_;
  std::unique_ptr<graspd::drivers::transport::PtyPair> pty_;
  int slave_ = -1, wake_ = -1, epoll_ = -1;
  std::vector<int> server_fds_, client_fds_;
  std::vector<EventTimes> times_;
  std::atomic<std::uint64_t> events_{0};
  std::mutex mutex_;
  std::deque<std::uint64_t> queue_;
  std::vector<std::pair<std::uint64_t, Nanos>> receipts_;
  std::atomic<bool> stop_{false};
};

}  // namespace

int main(int argc, char** argv) {
  Args a;
  CLI::App app{"The latency floor of graspd's path on this machine: a pty, a thread hand-off, one send(2) per "
               "subscriber (or one io_uring batch) and an epoll client, with no daemon work in between (see bench/RESULTS.md)"};
  app.add_option("--subscribers", a.subscribers, "Subscriber counts, one run each")->delimiter(',')
      ->capture_default_str();
  app.add_option("--seconds", a.seconds, "Longest run, s")->capture_default_str()->check(CLI::Range(0.1, 120.0));
  app.add_option("--max-events", a.max_events, "Most events a run, each sent to every subscriber")
      ->capture_default_str()->check(CLI::Range(1, 100000));
  app.add_option("--rate", a.rate_hz, "Events per second (the glove's record rate)")->capture_default_str()
      ->check(CLI::Range(1.0, 2000.0));
  app.add_option("--frame-bytes", a.frame_bytes, "Bytes sent per subscriber and event (default: a framed "
                 "Prediction with two 22-angle handshapes)")->check(CLI::Range(8, 1 << 20));
  app.add_option("--reader", a.reader, "The client: read = one read(2) per socket epoll reports ready, io_uring = "
                 "all of them in one io_uring call (graspd_load's --reader)")
      ->capture_default_str()->check(CLI::IsMember({"read", "io_uring"}));
  app.add_option("--fan-out", a.fan_out, "send: one send(2) per subscriber; io_uring: every subscriber's send in "
                 "one io_uring call (graspd's server.io_uring)")->capture_default_str()
      ->check(CLI::IsMember({"send", "io_uring"}));
  CLI11_PARSE(app, argc, argv);
  try {
    if (a.frame_bytes == 0) a.frame_bytes = prediction_frame_bytes();
    rlimit files{};  // two descriptors a subscriber
    if (::getrlimit(RLIMIT_NOFILE, &files) == 0 && files.rlim_cur < files.rlim_max) {
      files.rlim_cur = files.rlim_max;
      (void)::setrlimit(RLIMIT_NOFILE, &files);
    }
    double load[3] = {0, 0, 0};
    (void)::getloadavg(load, 3);
    std::cout << fmt::format("machine: nproc {}, loadavg {:.2f} {:.2f} {:.2f}; {} bytes per event and subscriber, "
                             "{:.0f} Hz; fan-out {}, reader {}\n", std::thread::hardware_concurrency(), load[0], load[1],
                             load[2], a.frame_bytes, a.rate_hz, a.fan_out, a.reader);
    for (const std::size_t n : a.subscribers) {
      FloorRun run(a, n);
      run.run();
      run.report();
    }
  } catch (const std::exception& e) {
    std::cerr << "graspd_socket_floor: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
