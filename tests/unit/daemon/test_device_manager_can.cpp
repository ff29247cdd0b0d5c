// The exoskeleton over CAN in the device manager: transport = "can" opens SocketCAN on the configured interface
// (skipped where the kernel has none) and, through the same path with an injected CanTransport factory playing a
// candump capture, its samples reach the pipeline and its frames reach on_raw with their CAN ids.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>
#include <vector>

#include "core/subject.hpp"
#include "capture/device_manager.hpp"
#include "capture/pipeline.hpp"
#include "drivers/transport/can.hpp"
#include "drivers/transport/candump.hpp"

namespace graspd::capture {
namespace {

namespace tp = drivers::transport;
namespace v1 = graspd::v1;

const std::string kCapture = std::string(GRASPD_SOURCE_DIR) + "/tests/unit/daemon/data/gypsy_can_60_frames.candump";

class CountingSink final : public EventSink {
 public:
  void publish(const v1::Prediction&) override {}
  void publish(const v1::FusedFrame&) override {}
  void publish(const v1::DeviceStatus& s) override {
    std::lock_guard lock(mutex);
    statuses.push_back(s);
  }
  void publish(const v1::SessionEvent&) override {}
  std::mutex mutex;
  std::vector<v1::DeviceStatus> statuses;
};

DeviceConfig can_exo(const std::string& interface) {
  DeviceConfig d;
  d.name = "exo";
  d.kind = "gypsy";
  d.transport = "can";
  d.can_interface = interface;
  return d;
}

// Runs the device manager on the exoskeleton alone until `enough` holds or 5 s pass.
template <class Done>
void run_until(DeviceManager& m, Done enough) {
  ASSERT_TRUE(m.start());
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (!enough() && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  m.stop();
}

TEST(DeviceManagerCan, RealSocketCanInterfaceDeliversSamples) {
  auto probe = tp::SocketCanTransport::open("vcan0");
  if (!probe) GTEST_SKIP() << "no SocketCAN interface vcan0 here: " << probe.error().message;
  // A vcan0 exists: the capture's frames are sent on it and the device manager must decode them.
  auto log = tp::load_candump(kCapture);
  ASSERT_TRUE(log) << log.error().message;
  std::atomic<int> samples{0};
  DeviceCallbacks cb;
  cb.on_exo = [&](const core::ExoSample&) { ++samples; };
  DeviceManager m({can_exo("vcan0")}, cb);
  std::atomic<bool> stop{false};
  std::thread sender([&] {
    while (!stop) {
      for (const auto& e : *log) (void)(*probe)->write_frame(e.frame);
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });
  run_until(m, [&] { return samples >= 20; });
  stop = true;
  sender.join();
  EXPECT_GE(samples.load(), 20);
}

TEST(DeviceManagerCan, WithoutSocketCanTheOpenFailureNamesTheDeviceAndInterface) {
  if (auto probe = tp::SocketCanTransport::open("graspdnocan0"); probe) GTEST_SKIP() << "interface exists";
  CountingSink sink;
  DeviceCallbacks cb;
  cb.on_status = [&](const v1::DeviceStatus& s) { sink.publish(s); };
  DeviceManager m({can_exo("graspdnocan0")}, cb);
  run_until(m, [&] {
    std::lock_guard lock(sink.mutex);
    return !sink.statuses.empty();
  });
  std::lock_guard lock(sink.mutex);
  ASSERT_FALSE(sink.statuses.empty());
  bool named = false;
  for (const auto& s : sink.statuses) named |= s.message().find("can graspdnocan0") != std::string::npos;
  EXPECT_TRUE(named) << sink.statuses.back().message();
}

TEST(DeviceManagerCan, CandumpCaptureThroughTheCanFactoryReachesThePipelineAndOnRaw) {
  auto subject = core::load_subject(std::string(GRASPD_SOURCE_DIR) + "/tests/fixtures/subjects/S01.toml");
  ASSERT_TRUE(subject) << subject.error().message;
  CountingSink sink;
  auto pipeline = Pipeline::create(sink, *subject);
  ASSERT_TRUE(pipeline) << pipeline.error().message;
  std::atomic<int> opens{0};
  DeviceManagerOptions o;
  o.can_factory = [&](const DeviceConfig& d) -> core::Result<std::unique_ptr<tp::CanTransport>> {
    EXPECT_EQ(d.can_interface, "can0");
    ++opens;
    tp::ReplayOptions ro;
    ro.pacing = tp::ReplayPacing::timed;  // the capture's 120 Hz, as an interface would deliver it
    ro.host_base_ns = core::monotonic_now_ns();
    auto replay = tp::CandumpReplay::open_file(kCapture, ro);
    if (!replay) return replay.error();
    return std::unique_ptr<tp::CanTransport>(std::move(*replay));
  };
  std::mutex mutex;
  std::vector<std::uint32_t> ids;
  std::size_t to_device = 0;
  DeviceCallbacks cb;
  Pipeline* p = pipeline->get();
  cb.on_exo = [p](const core::ExoSample& s) { p->on_exo(s); };
  cb.on_status = [&](const v1::DeviceStatus& s) { sink.publish(s); };
  cb.on_raw = [&](const RawChunk& c) {
    std::lock_guard lock(mutex);
    EXPECT_TRUE(c.is_can);
    EXPECT_EQ(c.device, "exo");
    if (c.direction == tp::Direction::to_device) ++to_device;
    ids.push_back(c.can_id);
  };
  DeviceManager m({can_exo("can0")}, cb, o);
  run_until(m, [&] { return p->stats().exo_samples >= 40; });
  EXPECT_GE(p->stats().exo_samples, 40u);
  EXPECT_GE(opens.load(), 1);
  std::lock_guard lock(mutex);
  // Every frame of the set: the sync (base id) and the five channel groups after it.
  for (std::uint32_t id = 0x300; id <= 0x305; ++id) {
    EXPECT_NE(std::find(ids.begin(), ids.end(), id), ids.end()) << std::hex << id;
  }
  EXPECT_EQ(to_device, 0u);
  std::lock_guard slock(sink.mutex);
  bool connected = false;
  for (const auto& s : sink.statuses) {
    connected |= s.state() == v1::DEVICE_STATE_CONNECTED && s.path() == "can0";
  }
  EXPECT_TRUE(connected);
}

}  // namespace
}  // namespace graspd::capture
