// graspd publishing to a real Mosquitto broker: graspd runs as its own process on the simulated subject's ptys
// and publishes to a broker this test starts on a free 127.0.0.1 port; libmosquitto subscribers check the
// topics of docs/mqtt.md (a session's events included), the retained status and online, the last will when graspd
// is killed, and that a broker killed mid-run costs the socket clients nothing, is logged once, and is used again
// when it is back.
#include <gtest/gtest.h>

#include <signal.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "daemon_harness.hpp"
#include "drivers/sim/reach.hpp"
#include "graspd/v1/mqtt.pb.h"
#include "mqtt_harness.hpp"
#include "tests/support/fixture_subject.hpp"

namespace graspd::e2e::mqtt {
namespace {

namespace fs = std::filesystem;
namespace v1 = graspd::v1;
using namespace std::chrono_literals;

const std::string kGraspd = std::string(GRASPD_BINARY_DIR) + "/daemon/graspd";

std::string read_file(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::size_t occurrences(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

std::string mqtt_section(std::uint16_t port, const std::string& rig) {
  return "[mqtt]\nenabled = true\nhost = \"127.0.0.1\"\nport = " + std::to_string(port) + "\nrig = \"" + rig +
         "\"\nkeepalive_s = 5\n";
}

// Connects to graspd's socket, retrying while graspd starts.
daemon::Client connect_when_up(const std::string& address, Process& graspd, const fs::path& log) {
  const auto end = std::chrono::steady_clock::now() + 10s;
  while (true) {
    auto c = daemon::Client::connect(address);
    if (c) return std::move(*c);
    if (std::chrono::steady_clock::now() > end || !graspd.running()) {
      throw std::runtime_error("graspd did not serve " + address + ":\n" + read_file(log));
    }
    std::this_thread::sleep_for(20ms);
  }
}

void set_object_and_tree(const std::string& address, const std::string& tree) {
  auto c = daemon::Client::connect(address);
  ASSERT_TRUE(c.ok()) << c.error().message;
  const auto& o = drivers::sim::TrialSpec{}.object;  // a box the simulated reach crosses (see pipeline_e2e_test)
  v1::ClientMessage set;
  set.mutable_set_object()->set_name("box");
  auto* ce = set.mutable_set_object()->mutable_center();
  ce->set_x(o.center_m.x), ce->set_y(o.center_m.y), ce->set_z(o.center_m.z);
  auto* sz = set.mutable_set_object()->mutable_size();
  sz->set_x(0.26), sz->set_y(0.26), sz->set_z(0.30);
  auto r = c->request(set);
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_TRUE(r->reply().ok()) << r->reply().error().message();
  v1::ClientMessage load;
  load.mutable_load_tree()->set_path(tree);
  r = c->request(load);
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_TRUE(r->reply().ok()) << r->reply().error().message();
}

std::vector<v1::Prediction> predictions(const std::vector<Received>& r, const std::string& topic, core::Nanos after_ns = 0) {
  std::vector<v1::Prediction> out;
  for (const auto& m : r) {
    if (m.topic != topic || m.at_ns < after_ns) continue;
    v1::Prediction p;
    EXPECT_TRUE(p.ParseFromString(m.payload)) << "a payload on " << topic << " is not a graspd.v1.Prediction";
    out.push_back(std::move(p));
  }
  return out;
}

// Predictions read from graspd's socket until `until`: their sequence numbers.
void read_socket_predictions(daemon::Client& c, core::Nanos until_ns, std::vector<std::uint64_t>& sequences) {
  while (core::monotonic_now_ns() < until_ns) {
    auto m = c.read(50 * core::kNsPerMs);
    if (!m) {
      ASSERT_EQ(m.error().code, ETIMEDOUT) << m.error().message;
      continue;
    }
    if (m->has_prediction()) {
      EXPECT_EQ(m->prediction().dropped_before(), 0u);
      sequences.push_back(m->prediction().sequence());
    }
  }
}

TEST(MqttE2E, PublishesTheRigRetainsStatusSurvivesTheBrokerAndLeavesItsLastWill) {
  const std::string tree = simulated_tree();
  ASSERT_FALSE(tree.empty());
  const fs::path dir = fresh_dir("mqtt");
  const core::Subject subject = fixture_subject("S01.toml");
  RunningRig rig(subject, 21);

  Broker broker(dir, free_port());
  broker.start();
  ASSERT_FALSE(::testing::Test::HasFatalFailure());
  Subscriber early(broker.port(), "graspd/r1/#", "test-early");

  const fs::path sock = dir / "g.sock";
  std::ofstream(dir / "graspd.toml") << "[listen.unix]\npath = \"" << sock.string() << "\"\ngroup = \"\"\n"
                                     << "[listen.tcp]\nenabled = false\n"
                                     << "[files]\nsubject = \"" << graspd::testing::fixture_subject_path("S01.toml") << "\"\n"
                                     << "[recorder]\nclips_dir = \"" << (dir / "clips").string() << "\"\n"
                                     << mqtt_section(broker.port(), "r1")
                                     << "[[device]]\nname = \"glove\"\nkind = \"cyberglove\"\npath = \"" << rig.glove_path() << "\"\n"
                                     << "[[device]]\nname = \"exo\"\nkind = \"gypsy\"\npath = \"" << rig.exo_path() << "\"\n";
  const fs::path log = dir / "graspd.log";
  Process graspd({kGraspd, "--config", (dir / "graspd.toml").string()}, log);
  const std::string address = "unix:" + sock.string();
  daemon::Client socket_client = connect_when_up(address, graspd, log);
  set_object_and_tree(address, tree);
  v1::ClientMessage sub;
  sub.mutable_subscribe()->add_streams(v1::STREAM_PREDICTIONS);
  sub.mutable_subscribe()->set_policy(v1::QUEUE_DROP_OLDEST);
  sub.mutable_subscribe()->set_queue_size(8192);
  ASSERT_TRUE(socket_client.request(sub).ok());
  {  // the publisher is a queued sink of the capture pipeline, beside the clients and the recorder
    auto c = daemon::Client::connect(address);
    ASSERT_TRUE(c.ok()) << c.error().message;
    v1::ClientMessage get;
    get.mutable_get_status();
    auto r = c->request(get);
    ASSERT_TRUE(r.ok()) << r.error().message;
    const v1::SinkStatus* mqtt_sink = nullptr;
    for (const auto& s : r->reply().status().sinks()) {
      if (s.name() == "mqtt") mqtt_sink = &s;
    }
    ASSERT_NE(mqtt_sink, nullptr) << r->reply().status().DebugString();
    EXPECT_TRUE(mqtt_sink->queued());
    EXPECT_EQ(mqtt_sink->capacity(), 1024u);
  }

  // online goes true at connect; predictions and fused frames follow, in order.
  ASSERT_TRUE(early.wait_for(15s, [](const auto& r) {
    return count(r, "graspd/r1/prediction") >= 200 && count(r, "graspd/r1/fused") >= 200;
  })) << "predictions " << count(early.received(), "graspd/r1/prediction") << "\n" << read_file(log);
  {
    const auto r = early.received();
    const Received* online = last(r, "graspd/r1/online");
    ASSERT_NE(online, nullptr);
    EXPECT_EQ(online->payload, "true");
    const auto p = predictions(r, "graspd/r1/prediction");
    for (std::size_t i = 1; i < p.size(); ++i) ASSERT_GT(p[i].sequence(), p[i - 1].sequence());
    EXPECT_EQ(p.back().sequence() - p.front().sequence() + 1, p.size()) << "a prediction is missing on the broker";
    EXPECT_FALSE(p.back().tree_version().empty());
    for (const auto& m : r) {
      if (m.topic != "graspd/r1/fused") continue;
      v1::FusedFrame f;
      ASSERT_TRUE(f.ParseFromString(m.payload));
      EXPECT_GT(f.t_ns(), 0);
    }
  }

  {  // glove sample read -> received, on this host's clock, over the same 2 s: through the broker and through a
     // fresh subscriber of graspd's socket
    daemon::Client fresh = connect_when_up(address, graspd, log);
    ASSERT_TRUE(fresh.request(sub).ok());
    std::vector<core::Nanos> broker_ns, socket_ns;
    const core::Nanos from = core::monotonic_now_ns(), until = from + 2 * core::kNsPerSec;
    while (core::monotonic_now_ns() < until) {
      auto m = fresh.read(50 * core::kNsPerMs);
      if (m && m->has_prediction() && m->prediction().arrival_ns() > from) {
        socket_ns.push_back(core::monotonic_now_ns() - m->prediction().arrival_ns());
      }
    }
    for (const auto& m : early.received()) {
      v1::Prediction p;
      if (m.topic == "graspd/r1/prediction" && p.ParseFromString(m.payload) && p.arrival_ns() > from) {
        broker_ns.push_back(m.at_ns - p.arrival_ns());
      }
    }
    const auto pct = [](std::vector<core::Nanos> v, double q) {
      std::sort(v.begin(), v.end());
      return v.empty() ? 0.0 : static_cast<double>(v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))]) * 1e-6;
    };
    std::printf("mqtt: glove -> subscriber p50 %.2f ms p99 %.2f ms over %zu predictions (socket: p50 %.2f ms p99 %.2f ms over %zu)\n",
                pct(broker_ns, 0.5), pct(broker_ns, 0.99), broker_ns.size(), pct(socket_ns, 0.5), pct(socket_ns, 0.99),
                socket_ns.size());
    ASSERT_FALSE(broker_ns.empty());
    EXPECT_LT(pct(broker_ns, 0.5), 100.0);  // a bound against a stuck queue, not a performance target
  }

  {  // a session's events on graspd/<rig>/session (QoS 1)
    auto c = daemon::Client::connect(address);
    ASSERT_TRUE(c.ok()) << c.error().message;
    v1::ClientMessage m;
    auto* st = m.mutable_session_start();
    st->set_session_id("mqtt-s1");
    st->set_object("box");
    st->add_angles_deg(0);
    st->set_attempts(1);
    st->mutable_object_center()->set_x(0.40);
    st->mutable_object_center()->set_y(-0.06);
    st->mutable_object_center()->set_z(-0.25);
    st->mutable_object_size()->set_x(0.06);
    st->mutable_object_size()->set_y(0.06);
    st->mutable_object_size()->set_z(0.12);
    auto r = c->request(m);
    ASSERT_TRUE(r.ok()) << r.error().message;
    ASSERT_TRUE(r->reply().ok()) << r->reply().error().message();
    ASSERT_TRUE(early.wait_for(5s, [](const auto& got) { return count(got, "graspd/r1/session") > 0; })) << read_file(log);
    v1::SessionEvent e;
    ASSERT_TRUE(e.ParseFromString(last(early.received(), "graspd/r1/session")->payload));
    EXPECT_EQ(e.kind(), v1::SessionEvent::SESSION_STARTED);
    EXPECT_EQ(e.session_id(), "mqtt-s1");
  }

  // A subscriber that connects late gets the retained status: both devices streaming, nothing dropped.
  const auto retained_status = [&](const char* id) {
    Subscriber late(broker.port(), "graspd/r1/status", id);
    EXPECT_TRUE(late.wait_for(5s, [](const auto& r) { return !r.empty(); }));
    const auto r = late.received();
    v1::RigStatus s;
    if (r.empty()) return s;
    EXPECT_TRUE(r.front().retained);
    EXPECT_TRUE(s.ParseFromString(r.front().payload));
    return s;
  };
  {
    const v1::RigStatus s = retained_status("test-late");
    EXPECT_EQ(s.topics_version(), 1u);
    EXPECT_EQ(s.rig(), "r1");
    ASSERT_EQ(s.devices_size(), 2) << s.DebugString();
    EXPECT_EQ(s.devices(0).device(), "glove");
    EXPECT_EQ(s.devices(1).device(), "exo");
    for (const auto& d : s.devices()) EXPECT_EQ(d.state(), v1::DEVICE_STATE_CONNECTED) << s.DebugString();
    EXPECT_GT(s.mqtt().published(), 0u);
    EXPECT_EQ(s.mqtt().dropped(), 0u);
    EXPECT_EQ(s.mqtt().connects(), 1u);
  }

  // The broker dies for 3 s: the socket client's predictions go on without a gap and graspd stays up.
  std::vector<std::uint64_t> socket_seq;
  read_socket_predictions(socket_client, core::monotonic_now_ns() + 200 * core::kNsPerMs, socket_seq);
  broker.kill_now();
  read_socket_predictions(socket_client, core::monotonic_now_ns() + 3 * core::kNsPerSec, socket_seq);
  ASSERT_TRUE(graspd.running()) << read_file(log);
  const core::Nanos back_ns = core::monotonic_now_ns();
  broker.start();
  ASSERT_FALSE(::testing::Test::HasFatalFailure());
  read_socket_predictions(socket_client, core::monotonic_now_ns() + 500 * core::kNsPerMs, socket_seq);
  ASSERT_GE(socket_seq.size(), 150u);
  for (std::size_t i = 1; i < socket_seq.size(); ++i) ASSERT_EQ(socket_seq[i], socket_seq[i - 1] + 1) << "at " << i;

  // Publishing resumes: graspd reconnects (its retries are 2 s apart at most), online is true again and the
  // status is retained again on the fresh broker.
  ASSERT_TRUE(early.wait_for(6s, [&](const auto& r) { return predictions(r, "graspd/r1/prediction", back_ns).size() >= 50; }))
      << read_file(log);
  {
    const auto r = early.received();
    core::Nanos first_ns = 0;
    for (const auto& m : r) {
      if (m.topic == "graspd/r1/prediction" && m.at_ns >= back_ns) {
        first_ns = m.at_ns;
        break;
      }
    }
    const double resumed_s = static_cast<double>(first_ns - back_ns) * 1e-9;
    std::printf("mqtt: predictions on the broker again %.2f s after it was back\n", resumed_s);
    EXPECT_LE(resumed_s, 3.5);  // graspd's retry (<= 2 s) plus this subscriber's own (1 s)
    const Received* online = last(r, "graspd/r1/online");
    ASSERT_NE(online, nullptr);
    EXPECT_EQ(online->payload, "true");
    EXPECT_GE(online->at_ns, back_ns);
  }
  {
    const v1::RigStatus s = retained_status("test-late-2");
    EXPECT_EQ(s.mqtt().connects(), 2u);
    EXPECT_EQ(s.devices_size(), 2);
  }
  const std::string during = read_file(log);
  EXPECT_EQ(occurrences(during, "mqtt: lost the broker 127.0.0.1:" + std::to_string(broker.port())), 1u) << during;
  EXPECT_EQ(occurrences(during, "mqtt: connected to the broker 127.0.0.1:" + std::to_string(broker.port()) + " after"), 1u)
      << during;

  // SIGKILL: no goodbye, so the broker publishes the last will: online = false, retained.
  const core::Nanos killed_ns = core::monotonic_now_ns();
  graspd.signal(SIGKILL);
  EXPECT_EQ(graspd.wait(5s), 128 + SIGKILL);
  ASSERT_TRUE(early.wait_for(5s, [](const auto& r) {
    const Received* o = last(r, "graspd/r1/online");
    return o && o->payload == "false";
  }));
  std::printf("mqtt: the last will arrived %.1f ms after SIGKILL\n",
              static_cast<double>(last(early.received(), "graspd/r1/online")->at_ns - killed_ns) * 1e-6);
  Subscriber after(broker.port(), "graspd/r1/online", "test-after");
  ASSERT_TRUE(after.wait_for(5s, [](const auto& r) { return !r.empty(); }));
  EXPECT_EQ(after.received().front().payload, "false");
  EXPECT_TRUE(after.received().front().retained);
  broker.stop();
}

// A broker that is not up when graspd starts is retried (logged once) and used as soon as it listens; a
// SIGTERM says goodbye with online = false itself.
TEST(MqttE2E, WaitsForABrokerThatIsNotUpYetAndSaysGoodbyeOnSigterm) {
  const fs::path dir = fresh_dir("mqtt-late");
  Broker broker(dir, free_port());
  std::ofstream(dir / "graspd.toml") << "[listen.unix]\npath = \"" << (dir / "g.sock").string() << "\"\ngroup = \"\"\n"
                                     << "[listen.tcp]\nenabled = false\n" << mqtt_section(broker.port(), "late-rig");
  const fs::path log = dir / "graspd.log";
  Process graspd({kGraspd, "--config", (dir / "graspd.toml").string()}, log);
  std::this_thread::sleep_for(2500ms);  // graspd has tried and retried by now
  ASSERT_TRUE(graspd.running()) << read_file(log);
  broker.start();
  ASSERT_FALSE(::testing::Test::HasFatalFailure());
  const core::Nanos up_ns = core::monotonic_now_ns();
  Subscriber s(broker.port(), "graspd/late-rig/#", "test-late-rig");
  ASSERT_TRUE(s.wait_for(5s, [](const auto& r) {
    const Received* o = last(r, "graspd/late-rig/online");
    return o && o->payload == "true" && count(r, "graspd/late-rig/status") > 0;
  })) << read_file(log);
  std::printf("mqtt: graspd online %.2f s after the broker listened\n",
              static_cast<double>(last(s.received(), "graspd/late-rig/online")->at_ns - up_ns) * 1e-9);
  v1::RigStatus status;
  ASSERT_TRUE(status.ParseFromString(last(s.received(), "graspd/late-rig/status")->payload));
  EXPECT_EQ(status.devices_size(), 0);  // no device pipeline runs without files.subject
  graspd.signal(SIGTERM);
  EXPECT_EQ(graspd.wait(5s), 0) << read_file(log);
  EXPECT_TRUE(s.wait_for(3s, [](const auto& r) {
    const Received* o = last(r, "graspd/late-rig/online");
    return o && o->payload == "false";
  }));
  const std::string text = read_file(log);
  EXPECT_EQ(occurrences(text, "mqtt: cannot reach the broker 127.0.0.1:" + std::to_string(broker.port())), 1u) << text;
  EXPECT_EQ(occurrences(text, "mqtt: connected to the broker"), 1u) << text;
  broker.stop();
}

// With the broker away the publisher's sink waits for it, holding the newest events; a SIGTERM still stops graspd
// at once (the sink is released, drains and the capture ends), and the socket clients were served meanwhile.
TEST(MqttE2E, StopsPromptlyWhileTheBrokerIsAway) {
  const fs::path dir = fresh_dir("mqtt-away");
  const core::Subject subject = fixture_subject("S01.toml");
  RunningRig rig(subject, 23);
  const fs::path sock = dir / "g.sock";
  std::ofstream(dir / "graspd.toml") << "[listen.unix]\npath = \"" << sock.string() << "\"\ngroup = \"\"\n"
                                     << "[listen.tcp]\nenabled = false\n"
                                     << "[files]\nsubject = \"" << graspd::testing::fixture_subject_path("S01.toml") << "\"\n"
                                     << "[recorder]\nclips_dir = \"" << (dir / "clips").string() << "\"\n"
                                     << mqtt_section(free_port(), "away")
                                     << "[[device]]\nname = \"glove\"\nkind = \"cyberglove\"\npath = \"" << rig.glove_path() << "\"\n"
                                     << "[[device]]\nname = \"exo\"\nkind = \"gypsy\"\npath = \"" << rig.exo_path() << "\"\n";
  const fs::path log = dir / "graspd.log";
  Process graspd({kGraspd, "--config", (dir / "graspd.toml").string()}, log);
  const std::string address = "unix:" + sock.string();
  daemon::Client c = connect_when_up(address, graspd, log);
  set_object_and_tree(address, simulated_tree());
  v1::ClientMessage sub;
  sub.mutable_subscribe()->add_streams(v1::STREAM_PREDICTIONS);
  ASSERT_TRUE(c.request(sub).ok());
  std::vector<std::uint64_t> seq;
  read_socket_predictions(c, core::monotonic_now_ns() + 2 * core::kNsPerSec, seq);
  EXPECT_GE(seq.size(), 100u);
  const auto t0 = std::chrono::steady_clock::now();
  graspd.signal(SIGTERM);
  EXPECT_EQ(graspd.wait(5s), 0) << read_file(log);
  const double stop_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("mqtt: graspd stopped %.2f s after SIGTERM with the broker away\n", stop_s);
  EXPECT_LT(stop_s, 3.0);
  EXPECT_EQ(occurrences(read_file(log), "mqtt: cannot reach the broker"), 1u) << read_file(log);
}

}  // namespace
}  // namespace graspd::e2e::mqtt
