// The pipeline's parts without devices: device path lookup (udev symlink, USB tty in a fake sysfs), the
// control requests and their errors, and the queries built from published fused frames.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <mutex>
#include <vector>

#include "core/subject.hpp"
#include "daemon/control.hpp"
#include "capture/device_manager.hpp"
#include "capture/pipeline.hpp"
#include "matcher/tag.hpp"
#include "tests/support/fixture_subject.hpp"

namespace graspd::capture {
namespace {

namespace fs = std::filesystem;
namespace v1 = graspd::v1;

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("graspd-pipeline-unit-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

struct RecordingSink final : EventSink {
  std::vector<v1::Prediction> predictions;
  std::vector<v1::FusedFrame> frames;
  std::vector<v1::DeviceStatus> statuses;
  void publish(const v1::Prediction& p) override { predictions.push_back(p); }
  void publish(const v1::FusedFrame& f) override { frames.push_back(f); }
  void publish(const v1::DeviceStatus& s) override { statuses.push_back(s); }
  void publish(const v1::SessionEvent&) override {}
};

core::Subject subject() { return graspd::testing::load_fixture_subject("S01.toml"); }

TEST(DeviceLookup, UdevSymlinkIsFoundUnderTheDevRootAndItsAbsenceNamesTheDevice) {
  const fs::path dev = temp_dir("udev");
  DeviceConfig d;
  d.name = "glove";
  d.kind = "cyberglove";
  d.udev_symlink = "graspd/cyberglove";
  DeviceManagerOptions o;
  o.dev_root = dev.string();
  auto missing = resolve_device_path(d, o);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("glove"), std::string::npos) << missing.error().message;
  EXPECT_NE(missing.error().message.find("graspd/cyberglove"), std::string::npos) << missing.error().message;
  fs::create_directories(dev / "graspd");
  fs::create_symlink("/dev/null", dev / "graspd/cyberglove");
  auto found = resolve_device_path(d, o);
  ASSERT_TRUE(found.ok()) << found.error().message;
  EXPECT_EQ(*found, (dev / "graspd/cyberglove").string());
}

TEST(DeviceLookup, UsbPortPathLeadsToItsTtyInSysfs) {
  const fs::path sys = temp_dir("sysfs");
  fs::create_directories(sys / "bus/usb/devices/1-2.3:1.0/ttyUSB4");
  fs::create_directories(sys / "bus/usb/devices/1-2:1.0/ttyUSB0");  // another device's
  fs::create_directories(sys / "bus/usb/devices/3-1:1.0/tty/ttyACM1");
  auto ftdi = usb_tty_for_port(sys.string(), "/dev", "1-2.3");
  ASSERT_TRUE(ftdi.ok()) << ftdi.error().message;
  EXPECT_EQ(*ftdi, "/dev/ttyUSB4");
  auto acm = usb_tty_for_port(sys.string(), "/dev", "3-1");
  ASSERT_TRUE(acm.ok()) << acm.error().message;
  EXPECT_EQ(*acm, "/dev/ttyACM1");
  auto none = usb_tty_for_port(sys.string(), "/dev", "4-1");
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.error().message.find("4-1"), std::string::npos) << none.error().message;
}

TEST(DeviceManagerStart, RefusesAnUnknownKindNamingTheKey) {
  DeviceConfig d;
  d.name = "wand";
  d.kind = "vicon";
  d.path = "/dev/null";
  DeviceManager m({d}, {});
  auto st = m.start();
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message.find("devices.wand.kind"), std::string::npos) << st.error().message;
}

TEST(DeviceManagerRun, AnAbsentDeviceIsReportedOfflineAndRetriedWithoutBlocking) {
  const fs::path dev = temp_dir("absent");
  DeviceConfig d;
  d.name = "exo";
  d.kind = "gypsy";
  d.path = (dev / "nothing").string();
  std::mutex mu;
  std::vector<v1::DeviceStatus> seen;
  DeviceCallbacks cb;
  cb.on_status = [&](const v1::DeviceStatus& s) {
    std::lock_guard lock(mu);
    seen.push_back(s);
  };
  DeviceManager m({d}, cb);
  ASSERT_TRUE(m.start().ok());
  const auto statuses = m.statuses();
  ASSERT_EQ(statuses.size(), 1u);
  EXPECT_EQ(statuses[0].device(), "exo");
  EXPECT_NE(statuses[0].state(), v1::DEVICE_STATE_CONNECTED);
  m.stop();  // returns promptly although the device never appeared
}

TEST(PipelineControl, SetObjectRejectsAMissingOrNonPositiveBoxNamingTheField) {
  RecordingSink sink;
  auto p = Pipeline::create(sink, subject());
  ASSERT_TRUE(p.ok()) << p.error().message;
  v1::ClientMessage m;
  m.mutable_set_object()->mutable_center()->set_x(0.1);
  v1::Reply r;
  (*p)->handle(m, r);
  ASSERT_TRUE(r.has_error());
  EXPECT_EQ(r.error().code(), v1::ERROR_INVALID_ARGUMENT);
  EXPECT_NE(r.error().message().find("set_object.size"), std::string::npos);
  m.mutable_set_object()->mutable_size()->set_x(0.1);  // y and z stay 0
  v1::Reply r2;
  (*p)->handle(m, r2);
  ASSERT_TRUE(r2.has_error());
  EXPECT_NE(r2.error().message().find("> 0"), std::string::npos);
  m.mutable_set_object()->set_name("cup");
  m.mutable_set_object()->mutable_size()->set_y(0.1);
  m.mutable_set_object()->mutable_size()->set_z(0.1);
  v1::Reply r3;
  (*p)->handle(m, r3);
  EXPECT_TRUE(r3.ok());
  v1::ServerStatus s;
  (*p)->fill_status(s);
  EXPECT_EQ(s.object_name(), "cup");
  EXPECT_TRUE(s.pipeline_running());
  EXPECT_EQ(s.tree_version(), "");
}

TEST(PipelineControl, LoadTreeOfAMissingFileIsAnErrorNamingThePath) {
  RecordingSink sink;
  auto p = Pipeline::create(sink, subject());
  ASSERT_TRUE(p.ok());
  v1::ClientMessage m;
  m.mutable_load_tree()->set_path("/nonexistent/tree.gmt");
  v1::Reply r;
  (*p)->handle(m, r);
  ASSERT_TRUE(r.has_error());
  EXPECT_NE(r.error().message().find("/nonexistent/tree.gmt"), std::string::npos) << r.error().message();
  m.mutable_start_trial();
  v1::Reply r2;
  (*p)->handle(m, r2);
  EXPECT_EQ(r2.error().code(), v1::ERROR_NOT_AVAILABLE);
}

TEST(ControlRouterTest, AnswersNotAvailableUntilAHandlerIsAttached) {
  daemon::ControlRouter router;
  v1::ClientMessage m;
  m.mutable_set_object();
  v1::Reply before;
  router.handle(m, before);
  EXPECT_EQ(before.error().code(), v1::ERROR_NOT_AVAILABLE);
  RecordingSink sink;
  auto p = Pipeline::create(sink, subject());
  ASSERT_TRUE(p.ok());
  router.attach(p->get());
  v1::Reply after;
  router.handle(m, after);
  EXPECT_EQ(after.error().code(), v1::ERROR_INVALID_ARGUMENT);  // the pipeline's answer: no centre
}

v1::FusedFrame frame(double wx, bool stale = false) {
  v1::FusedFrame f;
  f.set_stale(stale);
  f.mutable_shoulder()->set_z(1.4);
  f.mutable_elbow()->set_y(-0.1), f.mutable_elbow()->set_z(1.1);
  f.mutable_wrist()->set_x(wx), f.mutable_wrist()->set_y(-0.3), f.mutable_wrist()->set_z(1.1);
  return f;
}

TEST(FusedFrameQuery, VelocityIsTheDifferenceFromThePreviousFrameAndZeroAfterAStaleOne) {
  const matcher::ObjectBox box{{0.1, -0.4, 1.15}, {0.06, 0.06, 0.12}};
  const v1::FusedFrame a = frame(0.10), b = frame(0.13), s = frame(0.0, true);
  const auto q = fused_frame_query(&a, b, box);
  EXPECT_NEAR(q.arm.velocity.x, 0.03, 1e-12);
  EXPECT_EQ(q.arm.velocity.y, 0.0);
  EXPECT_EQ(q.effector_m.x, 0.13);
  EXPECT_EQ(q.arm, matcher::arm_components_live(arm_positions(a), arm_positions(b)));
  const auto after_stale = fused_frame_query(&s, b, box);
  EXPECT_EQ(after_stale.arm.velocity, core::Vec3{});
  const auto first = fused_frame_query(nullptr, b, box);
  EXPECT_EQ(first.arm.velocity, core::Vec3{});
  EXPECT_EQ(first.arm.forearm, q.arm.forearm);
}

}  // namespace
}  // namespace graspd::capture
