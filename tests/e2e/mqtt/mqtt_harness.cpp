// The MQTT end-to-end tests' broker, subscriber and child processes (see mqtt_harness.hpp).
#include "mqtt_harness.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <mosquitto.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <gtest/gtest.h>

namespace graspd::e2e::mqtt {

namespace fs = std::filesystem;

Process::Process(const std::vector<std::string>& argv, const fs::path& log) {
  pid_ = ::fork();
  if (pid_ == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    ::execv(args[0], args.data());
    ::_exit(127);
  }
  if (pid_ < 0) throw std::runtime_error("fork failed");
}

Process& Process::operator=(Process&& o) noexcept {
  if (this != &o) {
    if (running()) wait(std::chrono::milliseconds(0));  // kills it
    pid_ = o.pid_;
    status_ = o.status_;
    o.pid_ = -1;
  }
  return *this;
}

Process::~Process() {
  if (pid_ > 0 && running()) {
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
  }
}

bool Process::running() {
  if (pid_ <= 0 || status_ >= 0) return false;
  int st = 0;
  if (::waitpid(pid_, &st, WNOHANG) == pid_) {
    status_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    return false;
  }
  return true;
}

void Process::signal(int sig) {
  if (running()) ::kill(pid_, sig);
}

int Process::wait(std::chrono::milliseconds within) {
  const auto end = std::chrono::steady_clock::now() + within;
  while (running()) {
    if (std::chrono::steady_clock::now() >= end) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
      status_ = 1000;
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return status_;
}

std::uint16_t free_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t n = sizeof a;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n) != 0) {
    ::close(fd);
    throw std::runtime_error("free_port: bind failed");
  }
  ::close(fd);
  return ntohs(a.sin_port);
}

namespace {
bool accepts(std::uint16_t port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(port);
  const bool ok = ::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  ::close(fd);
  return ok;
}
}  // namespace

Broker::Broker(const fs::path& dir, std::uint16_t port) : dir_(dir), port_(port) {
  std::ofstream(dir_ / "mosquitto.conf") << "listener " << port_ << " 127.0.0.1\n"
                                         << "allow_anonymous true\n"
                                         << "persistence false\n"
                                         << "set_tcp_nodelay true\n"
                                         << "log_dest stdout\n"
                                         << "log_type error\nlog_type warning\nlog_type notice\n";
}

void Broker::start() {
  ++starts_;
  process_ = Process({GRASPD_MOSQUITTO_EXE, "-c", (dir_ / "mosquitto.conf").string()}, dir_ / "mosquitto.log");
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (!accepts(port_)) {
    if (std::chrono::steady_clock::now() > end || !process_.running()) {
      FAIL() << "mosquitto did not listen on 127.0.0.1:" << port_ << ":\n" << log();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

void Broker::kill_now() {
  process_.signal(SIGKILL);
  process_.wait(std::chrono::seconds(5));
}

void Broker::stop() {
  process_.signal(SIGTERM);
  EXPECT_EQ(process_.wait(std::chrono::seconds(5)), 0) << log();
}

std::string Broker::log() const {
  std::ifstream in(dir_ / "mosquitto.log");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

Subscriber::Subscriber(std::uint16_t port, const std::string& filter, const std::string& id) : filter_(filter) {
  mosquitto_lib_init();
  mosq_ = mosquitto_new(id.c_str(), true, this);
  if (!mosq_) throw std::runtime_error("mosquitto_new failed");
  mosquitto_connect_callback_set(mosq_, &Subscriber::on_connect);
  mosquitto_message_callback_set(mosq_, &Subscriber::on_message);
  mosquitto_reconnect_delay_set(mosq_, 1, 1, false);
  if (int rc = mosquitto_connect(mosq_, "127.0.0.1", port, 5); rc != MOSQ_ERR_SUCCESS) {
    throw std::runtime_error("subscriber: connect 127.0.0.1:" + std::to_string(port) + ": " + mosquitto_strerror(rc));
  }
  mosquitto_loop_start(mosq_);
}

Subscriber::~Subscriber() {
  mosquitto_disconnect(mosq_);
  mosquitto_loop_stop(mosq_, false);
  mosquitto_destroy(mosq_);
}

void Subscriber::on_connect(mosquitto* m, void* self, int rc) {
  if (rc == 0) mosquitto_subscribe(m, nullptr, static_cast<Subscriber*>(self)->filter_.c_str(), 1);
}

void Subscriber::on_message(mosquitto*, void* self, const mosquitto_message* msg) {
  auto* s = static_cast<Subscriber*>(self);
  Received r;
  r.topic = msg->topic;
  r.payload.assign(static_cast<const char*>(msg->payload), static_cast<std::size_t>(msg->payloadlen));
  r.retained = msg->retain;
  r.at_ns = core::monotonic_now_ns();
  {
    std::lock_guard lock(s->mutex_);
    s->received_.push_back(std::move(r));
  }
  s->changed_.notify_all();
}

std::vector<Received> Subscriber::received() const {
  std::lock_guard lock(mutex_);
  return received_;
}

bool Subscriber::wait_for(std::chrono::milliseconds within, const std::function<bool(const std::vector<Received>&)>& done) const {
  std::unique_lock lock(mutex_);
  return changed_.wait_for(lock, within, [&] { return done(received_); });
}

std::size_t count(const std::vector<Received>& r, const std::string& topic) {
  std::size_t n = 0;
  for (const auto& m : r) n += m.topic == topic;
  return n;
}

const Received* last(const std::vector<Received>& r, const std::string& topic) {
  for (auto it = r.rbegin(); it != r.rend(); ++it) {
    if (it->topic == topic) return &*it;
  }
  return nullptr;
}

}  // namespace graspd::e2e::mqtt
