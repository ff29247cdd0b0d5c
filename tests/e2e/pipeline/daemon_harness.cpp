// The in-process graspd of the end-to-end tests (see daemon_harness.hpp).
#include "daemon_harness.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <mutex>

#include "tests/support/fixture_subject.hpp"
#include "tests/support/sim_session.hpp"

namespace graspd::e2e {

namespace fs = std::filesystem;
namespace v1 = graspd::v1;

namespace {
drivers::sim::TrialSequence looping_session(const core::Subject& subject, std::uint64_t seed) {
  drivers::sim::SubjectStyle style;
  style.rest_s = 0.2;
  style.reach_s = 0.8;
  style.hold_s = 0.3;
  style.return_s = 0.8;
  auto seq = graspd::testing::one_trial_per_angle(subject, style, {0, 30, 60, 90}, seed, true);
  if (!seq) throw std::runtime_error("sim session: " + seq.error().message);
  return std::move(*seq);
}
}  // namespace

void TimingSink::publish(const v1::Prediction& p) {
  {
    std::lock_guard lock(mutex_);
    published_[p.sequence()] = core::monotonic_now_ns();
  }
  inner_->publish(p);
}

std::optional<core::Nanos> TimingSink::published_ns(std::uint64_t sequence) const {
  std::lock_guard lock(mutex_);
  auto it = published_.find(sequence);
  if (it == published_.end()) return std::nullopt;
  return it->second;
}

RunningRig::RunningRig(const core::Subject& subject, std::uint64_t seed) {
  drivers::sim::RigOptions o;
  o.seed = seed;
  auto rig = drivers::sim::SimRig::open(looping_session(subject, seed), o);
  if (!rig) throw std::runtime_error("SimRig: " + rig.error().message);
  rig_ = std::move(*rig);
  thread_ = std::thread([this] { (void)rig_->run(stop_); });
}

RunningRig::~RunningRig() {
  stop_.store(true);
  thread_.join();
}

Daemon::Daemon(const fs::path& dir, const core::Subject& subject, capture::PipelineOptions options)
    : dir_(dir), socket_(dir / "graspd.sock") {
  daemon::Config c;
  c.unix_listener.path = socket_.string();
  c.unix_listener.group = "";
  c.tcp_listener.enabled = false;
  c.queue.max_size = 8192;
  c.devices = rig_devices();
  daemon::ServerOptions so;
  so.socket_activation = false;
  server_ = std::make_unique<daemon::Server>(c, router_, so);
  if (auto st = server_->start(); !st) throw std::runtime_error("server: " + st.error().message);
  timing_.attach(server_.get());
  auto p = capture::Pipeline::create(timing_, subject, options);
  if (!p) throw std::runtime_error(p.error().message);
  pipeline_ = std::move(*p);
  router_.attach(pipeline_.get());
  server_->start_thread();
  capture::DeviceManagerOptions dmo;
  dmo.dev_root = dir.string();
  capture::DeviceCallbacks cb;
  cb.on_glove = [this](const core::GloveSample& s) { pipeline_->on_glove(s); };
  cb.on_exo = [this](const core::ExoSample& s) { pipeline_->on_exo(s); };
  cb.on_status = [this](const v1::DeviceStatus& s) { server_->publish(s); };
  devices_ = std::make_unique<capture::DeviceManager>(c.devices, cb, dmo);
  if (auto st = devices_->start(); !st) throw std::runtime_error(st.error().message);
}

Daemon::~Daemon() {
  devices_->stop();
  router_.attach(nullptr);
  server_->stop();
  server_.reset();
}

void Daemon::plug(const RunningRig& rig) { link_rig(dir_, rig); }

void Daemon::unplug() {
  for (const char* name : {"glove", "exo"}) {
    std::error_code ec;
    fs::remove(dir_ / name, ec);
  }
}

std::vector<capture::DeviceConfig> rig_devices() {
  capture::DeviceConfig glove;
  glove.name = "glove";
  glove.kind = "cyberglove";
  glove.udev_symlink = "glove";
  capture::DeviceConfig exo;
  exo.name = "exo";
  exo.kind = "gypsy";
  exo.udev_symlink = "exo";
  return {glove, exo};
}

void link_rig(const fs::path& dir, const RunningRig& rig) {
  for (const auto& [name, target] : {std::pair{"glove", rig.glove_path()}, std::pair{"exo", rig.exo_path()}}) {
    const fs::path link = dir / name;
    const fs::path tmp = dir / (std::string(name) + ".new");
    std::error_code ec;
    fs::remove(tmp, ec);
    fs::create_symlink(target, tmp);
    fs::rename(tmp, link);  // atomic, as udev replaces its links
  }
}

core::Subject fixture_subject(const std::string& name) {
  auto s = core::load_subject(graspd::testing::fixture_subject_path(name));
  if (!s) throw std::runtime_error(s.error().message);
  return *s;
}

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("graspd-pipeline-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string graspctl() { return std::string(GRASPD_BINARY_DIR) + "/tools/graspctl/graspctl"; }

std::string run(const std::string& command) {
  std::string out;
  FILE* p = ::popen(command.c_str(), "r");
  if (!p) {
    ADD_FAILURE() << "popen: " << command;
    return "";
  }
  std::array<char, 4096> buf{};
  while (std::size_t n = std::fread(buf.data(), 1, buf.size(), p)) out.append(buf.data(), n);
  const int rc = ::pclose(p);
  if (rc != 0) {
    ADD_FAILURE() << command << " exited " << rc;
    return "";
  }
  return out;
}

namespace {

// `graspctl sim dataset` (2 subjects, 2 attempts, seed 7) and a tree from it: from its tag lines, or from its clips.
std::string sim_tree(const std::string& name, bool from_clips) {
  const fs::path d = fresh_dir(name);
  run(graspctl() + " sim dataset --subjects 2 --attempts 2 --seed 7 --out " + (d / "data").string() + " >/dev/null");
  const std::string source = from_clips ? (d / "data").string() : "--tags " + (d / "data/tags.jsonl").string();
  run(graspctl() + " tree build " + source + " -o " + (d / "tree.gmt").string() + " >/dev/null 2>&1");
  return (d / "tree.gmt").string();
}

}  // namespace

std::string simulated_tree() {
  static const std::string path = sim_tree("tree", false);
  return path;
}

std::string simulated_blend_tree() {
  static const std::string path = sim_tree("blend-tree", true);
  return path;
}

daemon::Client subscribe(const std::string& address, const std::vector<v1::Stream>& streams) {
  auto c = daemon::Client::connect(address);
  if (!c) throw std::runtime_error(c.error().message);
  v1::ClientMessage m;
  for (v1::Stream s : streams) m.mutable_subscribe()->add_streams(s);
  m.mutable_subscribe()->set_policy(v1::QUEUE_DROP_OLDEST);
  m.mutable_subscribe()->set_queue_size(8192);
  auto r = c->request(m);
  if (!r) throw std::runtime_error(r.error().message);
  return std::move(*c);
}

}  // namespace graspd::e2e
