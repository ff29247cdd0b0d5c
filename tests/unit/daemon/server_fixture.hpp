// A Server on a temporary Unix socket and an ephemeral loopback TCP port, running on its own thread.
#pragma once

#include <gtest/gtest.h>

#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "daemon/server.hpp"
#include "test_client.hpp"

namespace graspd::daemon::testing {

// Records control requests and answers ok, filling the session status for session requests.
class RecordingControlHandler final : public ControlHandler {
 public:
  void handle(const graspd::v1::ClientMessage& request, graspd::v1::Reply& reply) override {
    names.push_back(graspd::v1::ClientMessage::descriptor()->FindFieldByNumber(request.body_case())->name());
    if (request.has_set_object() && request.set_object().name().empty()) {
      reply.mutable_error()->set_code(graspd::v1::ERROR_INVALID_ARGUMENT);
      reply.mutable_error()->set_message("set_object.name: required");
      return;
    }
    reply.set_ok(true);
  }
  void fill_status(graspd::v1::ServerStatus& status) override {
    status.set_pipeline_running(true);
    status.set_tree_version("test-tree-1");
  }
  std::vector<std::string> names;  // written on the server's control thread; read after a reply arrived
};

// Polls `done` until true or the deadline.
inline bool eventually(const std::function<bool()>& done, std::chrono::milliseconds within = std::chrono::seconds(5)) {
  const auto deadline = std::chrono::steady_clock::now() + within;
  while (std::chrono::steady_clock::now() < deadline) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return done();
}

// Reads every client's socket on this thread (one poll over all of them), handing each prediction to
// on_prediction(client index, prediction) until done() or the deadline; false on a closed socket or when the
// deadline came first.
inline bool read_predictions_until(
    std::vector<TestClient>& clients, std::chrono::milliseconds within,
    const std::function<void(std::size_t, const graspd::v1::Prediction&)>& on_prediction,
    const std::function<bool()>& done) {
  const auto deadline = std::chrono::steady_clock::now() + within;
  std::vector<pollfd> fds;
  for (auto& c : clients) fds.push_back({c.fd(), POLLIN, 0});
  char buf[65536];
  graspd::v1::ServerMessage m;
  while (!done() && std::chrono::steady_clock::now() < deadline) {
    if (poll(fds.data(), fds.size(), 100) <= 0) continue;
    for (std::size_t i = 0; i < fds.size(); ++i) {
      if (!(fds[i].revents & POLLIN)) continue;
      const auto n = recv(fds[i].fd, buf, sizeof buf, 0);
      if (n <= 0) return false;
      auto& d = clients[i].decoder();
      d.feed(buf, static_cast<std::size_t>(n));
      while (d.next(m).status == protocol::DecodeStatus::frame) {
        if (m.has_prediction()) on_prediction(i, m.prediction());
      }
    }
  }
  return done();
}

class ServerFixture : public ::testing::Test {
 protected:
  void SetUp() override {
    char dir[] = "/tmp/graspd-server-test-XXXXXX";
    ASSERT_NE(mkdtemp(dir), nullptr);
    dir_ = dir;
    config_.unix_listener.path = dir_ + "/graspd.sock";
    config_.unix_listener.group = "graspd-test-no-such-group";
    config_.tcp_listener.port = 0;
    DeviceConfig glove;
    glove.name = "glove";
    glove.kind = "cyberglove";
    glove.udev_symlink = "graspd/cyberglove";
    config_.devices.push_back(glove);
  }
  void TearDown() override {
    server_.reset();
    std::filesystem::remove_all(dir_);
  }
  void start(ServerOptions options = {}) {
    options.socket_activation = false;
    if (options.close_linger_ns == ServerOptions{}.close_linger_ns) options.close_linger_ns = 5 * core::kNsPerSec;
    server_ = std::make_unique<Server>(config_, handler_, options);
    auto s = server_->start();
    ASSERT_TRUE(s) << s.error().message;
    server_->start_thread();
  }
  TestClient unix_client(int rcvbuf = 0) { return TestClient::unix_socket(config_.unix_listener.path, rcvbuf); }
  TestClient tcp_client() { return TestClient::tcp(server_->tcp_port()); }
  // Connects and reads the Hello.
  TestClient connected_unix() {
    auto c = unix_client();
    graspd::v1::ServerMessage m;
    EXPECT_EQ(c.read(m), ReadStatus::message);
    EXPECT_TRUE(m.has_hello());
    return c;
  }
  // Adds `count` connected clients to `out`, each subscribed to predictions (policy, queue) with its reply read.
  // Call it under ASSERT_NO_FATAL_FAILURE.
  void add_prediction_subscribers(std::vector<TestClient>& out, int count, graspd::v1::DeliveryPolicy policy,
                                  std::uint32_t queue) {
    for (int i = 0; i < count; ++i) {
      out.push_back(connected_unix());
      ASSERT_TRUE(out.back().send(subscribe({graspd::v1::STREAM_PREDICTIONS}, policy, queue))) << "client " << i;
      graspd::v1::ServerMessage m;
      ASSERT_EQ(out.back().read(m), ReadStatus::message) << "client " << i;
      ASSERT_TRUE(m.has_subscribe_reply()) << "client " << i;
    }
  }

  std::string dir_;
  Config config_;
  RecordingControlHandler handler_;
  std::unique_ptr<Server> server_;
};

}  // namespace graspd::daemon::testing
