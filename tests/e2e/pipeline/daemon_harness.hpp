// An in-process graspd for the end-to-end tests: the real Server (a Unix socket in a temporary directory), the
// Pipeline and the DeviceManager, reading a SimRig's two ptys through udev-style symlinks that a test re-points
// to "replug" a device; plus helpers to build a tree with graspctl and to collect events with the Client.
#pragma once

#include <atomic>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "core/subject.hpp"
#include "daemon/client.hpp"
#include "daemon/control.hpp"
#include "capture/device_manager.hpp"
#include "capture/pipeline.hpp"
#include "daemon/server.hpp"
#include "drivers/sim/rig.hpp"

namespace graspd::e2e {

// The simulated subject on two ptys, running on its own thread until stopped (destroying it closes the ptys:
// an unplug).
class RunningRig {
 public:
  RunningRig(const core::Subject& subject, std::uint64_t seed);
  ~RunningRig();
  const std::string& glove_path() const { return rig_->glove_path(); }
  const std::string& exo_path() const { return rig_->exo_path(); }
  const drivers::sim::TrialSequence& sequence() const { return rig_->sequence(); }

 private:
  std::unique_ptr<drivers::sim::SimRig> rig_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

// Forwards to the server, noting when each prediction was published (by sequence), so that a test can add the
// server-to-subscriber time to the prediction's own arrival-to-publish latency.
class TimingSink final : public daemon::EventSink {
 public:
  void attach(daemon::EventSink* inner) { inner_ = inner; }
  void publish(const graspd::v1::Prediction& p) override;
  void publish(const graspd::v1::FusedFrame& f) override { inner_->publish(f); }
  void publish(const graspd::v1::DeviceStatus& s) override { inner_->publish(s); }
  void publish(const graspd::v1::SessionEvent& e) override { inner_->publish(e); }
  std::optional<core::Nanos> published_ns(std::uint64_t sequence) const;

 private:
  daemon::EventSink* inner_ = nullptr;
  mutable std::mutex mutex_;
  std::map<std::uint64_t, core::Nanos> published_;
};

// The two devices as graspd's configuration names them for a rig: "glove" (cyberglove) and "exo" (gypsy), each
// found through a udev-style symlink of its own name under the dev root.
std::vector<capture::DeviceConfig> rig_devices();
// Points <dir>/glove and <dir>/exo at the rig's ptys, each replaced atomically as udev replaces its links.
void link_rig(const std::filesystem::path& dir, const RunningRig& rig);

class Daemon {
 public:
  Daemon(const std::filesystem::path& dir, const core::Subject& subject, capture::PipelineOptions options);
  ~Daemon();
  void plug(const RunningRig& rig);  // points the symlinks at the rig's ptys
  // Removes the symlinks, as udev does when a device goes away: call it before the rig's ptys close, or the
  // daemon's reconnect could open whatever pty the kernel gives those numbers to next (another test's).
  void unplug();
  std::string address() const { return "unix:" + socket_.string(); }
  capture::Pipeline& pipeline() { return *pipeline_; }
  const TimingSink& timing() const { return timing_; }

 private:
  std::filesystem::path dir_, socket_;
  daemon::ControlRouter router_;
  TimingSink timing_;
  std::unique_ptr<daemon::Server> server_;
  std::unique_ptr<capture::Pipeline> pipeline_;
  std::unique_ptr<capture::DeviceManager> devices_;
};

core::Subject fixture_subject(const std::string& name);
std::filesystem::path fresh_dir(const std::string& name);
std::string graspctl();
// Runs a shell command; returns its stdout. Fails the test (and returns "") when it exits non-zero.
std::string run(const std::string& command);
// Builds a tree from `graspctl sim dataset` tags (deterministic), once per test binary.
std::string simulated_tree();
// The same sessions' clips through `graspctl tree build DIR`: a tree whose tags have contexts, so graspd serves the
// blend method from it.
std::string simulated_blend_tree();

// Subscribes and returns the client. Events are read by the caller.
daemon::Client subscribe(const std::string& address, const std::vector<graspd::v1::Stream>& streams);

}  // namespace graspd::e2e
