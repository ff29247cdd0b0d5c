// DeviceCallbacks::on_raw: the device manager hands both devices' wire traffic (the glove's start-up exchange in
// both directions, then the streams) to the callback, named and direction-tagged, with arrival times.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "daemon_harness.hpp"

namespace graspd::e2e {
namespace {

namespace fs = std::filesystem;
using drivers::transport::Direction;

struct Chunk {
  std::string device, kind;
  Direction direction;
  std::vector<std::uint8_t> bytes;
  core::Nanos host_ns;
  bool is_can;
};

TEST(DeviceManagerRaw, BothDevicesTrafficReachesOnRawWithDirectionAndArrivalTime) {
  const fs::path dir = fresh_dir("raw");
  const core::Subject subject = fixture_subject("S01.toml");
  RunningRig rig(subject, 21);
  link_rig(dir, rig);

  std::mutex mutex;
  std::vector<Chunk> chunks;
  std::atomic<int> glove_samples{0}, exo_samples{0};
  capture::DeviceCallbacks cb;
  cb.on_glove = [&](const core::GloveSample&) { ++glove_samples; };
  cb.on_exo = [&](const core::ExoSample&) { ++exo_samples; };
  cb.on_raw = [&](const capture::RawChunk& c) {
    std::lock_guard lock(mutex);
    chunks.push_back({std::string(c.device), std::string(c.kind), c.direction,
                      std::vector<std::uint8_t>(c.bytes.begin(), c.bytes.end()), c.host_ns, c.is_can});
  };
  capture::DeviceManagerOptions o;
  o.dev_root = dir.string();
  capture::DeviceManager manager(rig_devices(), cb, o);
  ASSERT_TRUE(manager.start());
  const core::Nanos deadline = core::monotonic_now_ns() + 5 * core::kNsPerSec;
  while ((glove_samples < 50 || exo_samples < 50) && core::monotonic_now_ns() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  manager.stop();
  ASSERT_GE(glove_samples.load(), 50);
  ASSERT_GE(exo_samples.load(), 50);

  std::lock_guard lock(mutex);
  std::map<std::pair<std::string, Direction>, std::size_t> bytes;
  std::map<std::pair<std::string, Direction>, core::Nanos> last_ns;
  for (const Chunk& c : chunks) {
    EXPECT_FALSE(c.bytes.empty());
    EXPECT_FALSE(c.is_can);
    EXPECT_EQ(c.kind, c.device == "glove" ? "cyberglove" : "gypsy");
    const auto key = std::pair{c.device, c.direction};
    bytes[key] += c.bytes.size();
    EXPECT_GE(c.host_ns, last_ns[key]) << c.device << " chunks out of time order";
    last_ns[key] = c.host_ns;
  }
  const auto moved = [&bytes](const std::string& device, Direction d) { return bytes[std::pair{device, d}]; };
  // The glove is commanded: its first tapped chunk is the host's (the start-up exchange), answered by the glove.
  auto first_glove = std::find_if(chunks.begin(), chunks.end(), [](const Chunk& c) { return c.device == "glove"; });
  ASSERT_NE(first_glove, chunks.end());
  EXPECT_EQ(first_glove->direction, Direction::to_device);
  EXPECT_GT(moved("glove", Direction::to_device), 0u);
  // Every sample came over the wire: the glove's records are at least 2 bytes each, the exo's frames more.
  EXPECT_GE(moved("glove", Direction::from_device), 2u * static_cast<std::size_t>(glove_samples.load()));
  EXPECT_GE(moved("exo", Direction::from_device), 2u * static_cast<std::size_t>(exo_samples.load()));
  EXPECT_EQ(moved("exo", Direction::to_device), 0u);  // the Gypsy only streams; nothing is written to it
}

}  // namespace
}  // namespace graspd::e2e
