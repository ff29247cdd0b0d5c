// graspctl's commands that talk to a running graspd: status, watch (live predictions and device status),
// object set, tree load. Over the Unix socket (--socket, default /run/graspd/graspd.sock) or TCP (--tcp
// HOST:PORT, with --token for control requests).
#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <filesystem>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <google/protobuf/util/json_util.h>

#include "daemon/client.hpp"
#include "tools/graspctl/commands.hpp"

namespace graspd::tools {
namespace {

namespace v1 = graspd::v1;
using core::Nanos;

struct Connection {
  std::string socket = "/run/graspd/graspd.sock";
  std::string tcp;    // HOST:PORT
  std::string token;
};

[[noreturn]] void fail(const std::string& what) {
  std::cerr << "graspctl " << what << "\n";
  throw CLI::RuntimeError(1);
}

void add_connection_options(CLI::App* cmd, Connection& c) {
  cmd->add_option("--socket", c.socket, "graspd's Unix socket")->capture_default_str();
  cmd->add_option("--tcp", c.tcp, "Talk to graspd over TCP instead: HOST:PORT (e.g. 127.0.0.1:7390)");
  cmd->add_option("--token", c.token, "The server's token (control requests over TCP need it)");
}

daemon::Client connect(const std::string& cmd, const Connection& c) {
  const std::string address = c.tcp.empty() ? "unix:" + c.socket : "tcp:" + c.tcp;
  auto client = daemon::Client::connect(address);
  if (!client) fail(cmd + ": connect " + address + ": " + client.error().message);
  if (!c.token.empty()) {
    v1::ClientMessage m;
    m.mutable_authenticate()->set_token(c.token);
    auto r = client->request(m);
    if (!r) fail(cmd + ": authenticate on " + address + ": " + r.error().message);
    if (r->reply().has_error()) fail(cmd + ": authenticate on " + address + ": " + r->reply().error().message());
  }
  return std::move(*client);
}

v1::Reply control(const std::string& cmd, const Connection& c, const v1::ClientMessage& m) {
  daemon::Client client = connect(cmd, c);
  auto r = client.request(m);
  if (!r) fail(cmd + ": " + r.error().message);
  if (!r->has_reply()) fail(cmd + ": " + client.address() + " sent no Reply");
  if (r->reply().has_error()) {
    fail(cmd + ": graspd refused (" + v1::ErrorCode_Name(r->reply().error().code()) + "): " + r->reply().error().message());
  }
  return r->reply();
}

std::string to_json(const google::protobuf::Message& m) {
  std::string out;
  google::protobuf::util::JsonPrintOptions o;
  o.preserve_proto_field_names = true;
  (void)google::protobuf::util::MessageToJsonString(m, &out, o);
  return out;
}

const char* short_state(v1::DeviceState s) {
  switch (s) {
    case v1::DEVICE_STATE_CONNECTED: return "connected";
    case v1::DEVICE_STATE_LOST: return "lost";
    case v1::DEVICE_STATE_RECONNECTING: return "reconnecting";
    case v1::DEVICE_STATE_OFFLINE: return "offline";
    default: return "unknown";
  }
}

const char* zone_text(v1::Zone z) {
  switch (z) {
    case v1::ZONE_FAR: return "far";
    case v1::ZONE_NEAR: return "near";
    case v1::ZONE_INSIDE: return "inside";
    default: return "?";
  }
}

// The device's sample rate, or "-" unless it is streaming (CONNECTED): the last rate of a device that is lost,
// reconnecting or offline is stale.
std::string rate_text(const v1::DeviceStatus& d) {
  if (d.state() != v1::DEVICE_STATE_CONNECTED) return "-";
  return fmt::format("{:.1f}", d.health().rate_hz());
}

// ---- status ------------------------------------------------------------------------------------------------
// DeviceHealth.latency_ns / latency_max_ns: arrival to taken by the pipeline, over the last health period.
std::string latency_text(const v1::DeviceHealth& h) {
  return fmt::format("latency {:.3f} ms (max {:.3f})", static_cast<double>(h.latency_ns()) / 1e6,
                     static_cast<double>(h.latency_max_ns()) / 1e6);
}

void run_status(const Connection& c, bool json) {
  v1::ClientMessage m;
  m.mutable_get_status();
  const v1::Reply r = control("status", c, m);
  const v1::ServerStatus& s = r.status();
  if (json) {
    std::cout << to_json(s) << "\n";
    return;
  }
  std::cout << fmt::format("graspd {}  up {:.1f} s  clients {}  subscribers {}\n", s.server_version(),
                           static_cast<double>(s.uptime_ns()) / 1e9, s.clients(), s.subscribers());
  std::cout << fmt::format("pipeline {}  tree {}  object {}{}\n", s.pipeline_running() ? "running" : "not attached",
                           s.tree_version().empty() ? "(none)" : s.tree_version(),
                           s.object_name().empty() ? "(none)" : s.object_name(),
                           s.object_margin_m() > 0 ? fmt::format(" (margin {} m)", s.object_margin_m()) : "");
  if (const v1::SessionStatus& ss = s.session(); !ss.session_id().empty()) {
    std::cout << fmt::format("session {} ({})  trial {}{}  {} of {} complete  in {}\n", ss.session_id(),
                             ss.active() ? "active" : "not active", ss.trial_id().empty() ? "(none)" : ss.trial_id(),
                             ss.trial_running() ? " running" : "", ss.clips_done(), ss.clips_total(), ss.session_dir());
  }
  for (const v1::DeviceStatus& d : s.devices()) {
    std::cout << fmt::format("device {} ({}) {}: {}  {} Hz, {} samples, {} reconnects, {} errors, {} — {}\n",
                             d.device(), d.kind(), d.path(), short_state(d.state()), rate_text(d),
                             d.health().samples(), d.health().reconnects(), d.health().errors(),
                             latency_text(d.health()), d.message());
  }
}

// ---- watch -------------------------------------------------------------------------------------------------
std::atomic<bool> g_watch_stop{false};

struct WatchArgs {
  Connection c;
  bool json = false;
  double seconds = 0.0;
};

std::string cf_bar(double cf) {
  const int n = std::clamp(static_cast<int>(std::lround(cf * 20.0)), 0, 20);
  return "[" + std::string(static_cast<std::size_t>(n), '#') + std::string(static_cast<std::size_t>(20 - n), '.') + "]";
}

std::string prediction_line(const v1::Prediction& p) {
  return fmt::format("#{:<7} zone {:<6} cf {:.2f} {} clip {} frame {:<5} distance {:.3f}{} latency {:.2f} ms",
                     p.sequence(), zone_text(p.zone()), p.cf(), cf_bar(p.cf()), p.tag().clip(), p.tag().frame(),
                     p.distance(), p.fallback() ? " (fallback)" : "", static_cast<double>(p.latency_ns()) / 1e6);
}

std::string device_line(const v1::DeviceStatus& d) {
  return fmt::format("device {:<6} {:<12} {:>6} Hz  {} samples  {} reconnects  {}  {}", d.device(),
                     short_state(d.state()), rate_text(d), d.health().samples(), d.health().reconnects(),
                     latency_text(d.health()), d.message());
}

void run_watch(const WatchArgs& a) {
  daemon::Client client = connect("watch", a.c);
  v1::ClientMessage m;
  m.mutable_subscribe()->add_streams(v1::STREAM_PREDICTIONS);
  m.mutable_subscribe()->add_streams(v1::STREAM_DEVICE_STATUS);
  m.mutable_subscribe()->set_policy(v1::QUEUE_DROP_OLDEST);
  m.mutable_subscribe()->set_queue_size(256);
  if (auto r = client.request(m); !r) fail("watch: subscribe: " + r.error().message);
  g_watch_stop.store(false);
  std::signal(SIGINT, [](int) { g_watch_stop.store(true); });
  std::signal(SIGTERM, [](int) { g_watch_stop.store(true); });
  const bool tty = !a.json && stdout_is_terminal();
  std::map<std::string, v1::DeviceStatus> devices;
  for (const v1::DeviceInfo& d : client.hello().devices()) {
    v1::DeviceStatus s;
    s.set_device(d.name());
    s.set_kind(d.kind());
    s.set_state(d.state());
    devices[d.name()] = s;
  }
  v1::Prediction last;
  std::uint64_t predictions = 0;
  Nanos next_draw = 0;
  const Nanos end = a.seconds > 0 ? core::monotonic_now_ns() + static_cast<Nanos>(a.seconds * 1e9) : INT64_MAX;
  std::size_t drawn_lines = 0;
  while (!g_watch_stop.load() && core::monotonic_now_ns() < end) {
    auto msg = client.read(50 * core::kNsPerMs);
    if (!msg) {
      if (msg.error().code == ETIMEDOUT) continue;
      fail("watch: " + msg.error().message);
    }
    if (msg->has_prediction()) {
      last = msg->prediction();
      ++predictions;
      if (a.json) std::cout << R"({"prediction":)" << to_json(last) << "}\n";
      else if (!tty) std::cout << prediction_line(last) << "\n";
    } else if (msg->has_device_status()) {
      const v1::DeviceStatus& d = msg->device_status();
      const bool changed = devices[d.device()].state() != d.state();
      devices[d.device()] = d;
      if (a.json) std::cout << R"({"device_status":)" << to_json(d) << "}\n";
      else if (!tty && changed) std::cout << device_line(d) << "\n";
    } else if (msg->has_error()) {
      fail("watch: graspd: " + msg->error().message());
    }
    if (!tty) {
      std::cout.flush();
      continue;
    }
    if (const Nanos now = core::monotonic_now_ns(); now >= next_draw) {
      next_draw = now + 100 * core::kNsPerMs;
      std::ostringstream o;
      if (drawn_lines) o << "\x1b[" << drawn_lines << "F";
      o << "\x1b[J" << "graspd " << client.address() << " — " << predictions << " predictions\n";
      std::size_t lines = 1;
      o << (predictions ? prediction_line(last) : std::string("(no prediction yet: is a tree loaded and an object set?)"))
        << "\n";
      ++lines;
      for (const auto& [name, d] : devices) {
        o << device_line(d) << "\n";
        ++lines;
      }
      drawn_lines = lines;
      std::cout << o.str() << std::flush;
    }
  }
}

// ---- object set, tree load ---------------------------------------------------------------------------------
struct ObjectArgs {
  Connection c;
  std::string name = "object";
  std::vector<double> center, size;
  double margin_m = 0.0;
};

void add_object(CLI::App& app) {
  auto* object = app.add_subcommand("object", "The object graspd predicts grasps of");
  object->require_subcommand(1);
  auto a = std::make_shared<ObjectArgs>();
  auto* set = object->add_subcommand("set", "Tell graspd the current object's box (lab frame, metres)");
  set->add_option("--center", a->center, "Box centre x,y,z (m)")->required()->delimiter(',')->expected(3);
  set->add_option("--size", a->size, "Box edges dx,dy,dz (m)")->required()->delimiter(',')->expected(3);
  set->add_option("--margin", a->margin_m, "Grasp margin (m): the zones use the box grown by this on every side "
                  "(0 = the plain box)")->capture_default_str()->check(CLI::NonNegativeNumber);
  set->add_option("--name", a->name, "A name for the object (shown by status)")->capture_default_str();
  add_connection_options(set, a->c);
  set->callback([a, set] {
    const bool name_given = set->count("--name") > 0;
    v1::ClientMessage m;
    auto* s = m.mutable_set_object();
    s->set_name(a->name);
    s->mutable_center()->set_x(a->center[0]), s->mutable_center()->set_y(a->center[1]), s->mutable_center()->set_z(a->center[2]);
    s->mutable_size()->set_x(a->size[0]), s->mutable_size()->set_y(a->size[1]), s->mutable_size()->set_z(a->size[2]);
    s->set_margin_m(a->margin_m);
    (void)control("object set", a->c, m);
    const std::string what = name_given ? "object " + a->name + " set"
                                        : "object set (no --name: status shows it as '" + a->name + "')";
    std::cout << fmt::format("{}: centre {},{},{} m, size {},{},{} m, margin {} m\n", what, a->center[0],
                             a->center[1], a->center[2], a->size[0], a->size[1], a->size[2], a->margin_m);
  });
}

struct TreeArgs {
  Connection c;
  std::string path;
};

void add_tree_load(CLI::App& app) {
  CLI::App* tree = nullptr;
  try {
    tree = app.get_subcommand("tree");
  } catch (const CLI::OptionNotFound&) {
    tree = app.add_subcommand("tree", "Move trees");
  }
  auto a = std::make_shared<TreeArgs>();
  auto* load = tree->add_subcommand("load", "Make graspd load a move tree (replacing the current one, no restart)");
  load->add_option("PATH", a->path, "Tree file, as a path on graspd's host (made absolute here)")->required();
  add_connection_options(load, a->c);
  load->callback([a] {
    std::error_code ec;
    const std::string path = std::filesystem::absolute(a->path, ec).string();
    v1::ClientMessage m;
    m.mutable_load_tree()->set_path(ec ? a->path : path);
    (void)control("tree load", a->c, m);
    v1::ClientMessage s;
    s.mutable_get_status();
    const v1::Reply r = control("tree load", a->c, s);
    std::cout << "tree " << path << " loaded, version " << r.status().tree_version() << "\n";
  });
}

}  // namespace

void add_daemon_commands(CLI::App& app) {
  {
    auto c = std::make_shared<Connection>();
    auto json = std::make_shared<bool>(false);
    auto* status = app.add_subcommand("status", "graspd's state: devices with health, tree, object, clients");
    add_connection_options(status, *c);
    status->add_flag("--json", *json, "One JSON object (ServerStatus's fields) instead of text");
    status->callback([c, json] { run_status(*c, *json); });
  }
  {
    auto a = std::make_shared<WatchArgs>();
    auto* watch = app.add_subcommand(
        "watch", "Live predictions (zone, cf bar, chosen clip/frame, distance, latency) and device status. A "
                 "terminal gets a live view; otherwise one line per prediction and per device state change");
    add_connection_options(watch, a->c);
    watch->add_flag("--json", a->json, "JSON lines: {\"prediction\":{…}} and {\"device_status\":{…}}");
    watch->add_option("--seconds", a->seconds, "Stop after this long (0 = until Ctrl-C)")->capture_default_str();
    watch->callback([a] { run_watch(*a); });
  }
  add_object(app);
  add_tree_load(app);
}

}  // namespace graspd::tools
