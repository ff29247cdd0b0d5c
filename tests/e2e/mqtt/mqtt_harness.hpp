// The MQTT end-to-end tests' pieces: Debian's mosquitto broker started on a free 127.0.0.1 port with a generated
// configuration (and stopped), a libmosquitto subscriber that records what it receives, and graspd run as its
// own process (so that it can be killed) with its stdout and stderr in a log file.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include "core/time.hpp"

struct mosquitto;
struct mosquitto_message;

namespace graspd::e2e::mqtt {

// A child process; the destructor kills one still running (SIGKILL) and reaps it.
class Process {
 public:
  Process() = default;
  Process(const std::vector<std::string>& argv, const std::filesystem::path& log);
  Process(Process&& o) noexcept : pid_(o.pid_), status_(o.status_) { o.pid_ = -1; }
  Process& operator=(Process&& o) noexcept;
  ~Process();
  bool running();                  // not exited yet (reaps it if it has)
  void signal(int sig);
  // Waits up to `within` for the exit: the exit code, 128 + the signal, or -1 on timeout (then it is killed).
  int wait(std::chrono::milliseconds within);
  pid_t pid() const { return pid_; }

 private:
  pid_t pid_ = -1;
  int status_ = -1;
};

std::uint16_t free_port();  // a 127.0.0.1 TCP port nothing listens on now

// mosquitto -c <dir>/mosquitto.conf: one TCP listener on 127.0.0.1:port, anonymous, no persistence.
class Broker {
 public:
  Broker(const std::filesystem::path& dir, std::uint16_t port);
  void start();      // returns once the port accepts connections (fails the test after 5 s)
  void kill_now();   // SIGKILL: the broker goes away without a word
  void stop();       // SIGTERM
  std::uint16_t port() const { return port_; }
  std::string log() const;

 private:
  std::filesystem::path dir_;
  std::uint16_t port_;
  Process process_;
  int starts_ = 0;
};

struct Received {
  std::string topic, payload;
  bool retained = false;
  core::Nanos at_ns = 0;  // host CLOCK_MONOTONIC at receipt
};

// A libmosquitto subscriber to `filter` (QoS 1), reconnecting and resubscribing on its own every second.
class Subscriber {
 public:
  Subscriber(std::uint16_t port, const std::string& filter, const std::string& id);
  ~Subscriber();
  Subscriber(const Subscriber&) = delete;
  Subscriber& operator=(const Subscriber&) = delete;
  std::vector<Received> received() const;
  // Waits up to `within` until `done(received)`; returns whether it came.
  bool wait_for(std::chrono::milliseconds within, const std::function<bool(const std::vector<Received>&)>& done) const;

 private:
  static void on_connect(mosquitto* m, void* self, int rc);
  static void on_message(mosquitto* m, void* self, const ::mosquitto_message* msg);
  std::string filter_;
  mosquitto* mosq_ = nullptr;
  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  std::vector<Received> received_;
};

std::size_t count(const std::vector<Received>& r, const std::string& topic);
const Received* last(const std::vector<Received>& r, const std::string& topic);

}  // namespace graspd::e2e::mqtt
