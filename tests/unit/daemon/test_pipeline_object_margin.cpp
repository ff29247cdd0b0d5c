// SetObject's grasp margin in the daemon's pipeline: the same box with a margin moves a live prediction's zone
// (the wrist 0.2 m from a 6 cm box is far; with a 0.25 m margin it is inside), status reports the margin, and a
// negative or non-finite margin is refused naming set_object.margin_m; SessionStart.object_margin_m likewise reaches
// the matcher and the recorded session.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "core/subject.hpp"
#include "core/time.hpp"
#include "capture/pipeline.hpp"
#include "capture/recording_host.hpp"
#include "matcher/move_tree.hpp"
#include "matcher/synthetic.hpp"
#include "recorder/session_manifest.hpp"
#include "tests/support/fixture_subject.hpp"
#include "tests/support/pipeline_feed.hpp"

namespace graspd::capture {
namespace {

namespace fs = std::filesystem;
namespace v1 = graspd::v1;

struct Sink final : EventSink {
  std::vector<v1::Prediction> predictions;
  std::vector<v1::FusedFrame> frames;
  void publish(const v1::Prediction& p) override { predictions.push_back(p); }
  void publish(const v1::FusedFrame& f) override { frames.push_back(f); }
  void publish(const v1::DeviceStatus&) override {}
  void publish(const v1::SessionEvent&) override {}
};

class PipelineObjectMargin : public ::testing::Test {
 protected:
  void SetUp() override {
    tree_ = fs::temp_directory_path() / ("graspd-object-margin-" + std::to_string(::getpid()) + ".gmt");
    auto built = matcher::MoveTree::build(matcher::synthetic_tags(500, 3));
    ASSERT_TRUE(built.ok()) << built.error().message;
    ASSERT_TRUE(built->save(tree_.string()).ok());
    auto p = Pipeline::create(sink_, subject_);
    ASSERT_TRUE(p.ok()) << p.error().message;
    pipeline_ = std::move(*p);
    ASSERT_TRUE(pipeline_->load_tree(tree_.string()).ok());
    t0_ = core::monotonic_now_ns();
  }
  void TearDown() override { fs::remove(tree_); }

  v1::Reply set_object(const core::Vec3& center, double margin_m) {
    v1::ClientMessage m;
    auto* s = m.mutable_set_object();
    s->set_name("box");
    s->mutable_center()->set_x(center.x), s->mutable_center()->set_y(center.y), s->mutable_center()->set_z(center.z);
    s->mutable_size()->set_x(0.06), s->mutable_size()->set_y(0.06), s->mutable_size()->set_z(0.12);
    s->set_margin_m(margin_m);
    v1::Reply r;
    pipeline_->handle(m, r);
    return r;
  }

  // `n` glove samples, each after an exoskeleton sample; the arm rocks by 4 counts (a few mm), so it moves but stays put.
  void feed(int n) {
    for (int k = 0; k < n; ++k, ++i_) {
      graspd::testing::feed_step(*pipeline_, subject_, t0_, i_, static_cast<std::uint16_t>(2048 + 4 * (i_ % 2)));
    }
  }

  // The zones of the predictions made since `from`.
  std::vector<v1::Zone> zones_since(std::size_t from) const {
    std::vector<v1::Zone> z;
    for (std::size_t i = from; i < sink_.predictions.size(); ++i) z.push_back(sink_.predictions[i].zone());
    return z;
  }

  core::Subject subject_ = graspd::testing::load_fixture_subject("S01.toml");
  fs::path tree_;
  Sink sink_;
  std::unique_ptr<Pipeline> pipeline_;
  core::Nanos t0_ = 0;
  int i_ = 0;
};

TEST_F(PipelineObjectMargin, AMarginMovesALivePredictionFromFarToInside) {
  ASSERT_TRUE(set_object({10, 10, 10}, 0.0).ok());
  feed(4);
  ASSERT_FALSE(sink_.frames.empty());
  const v1::Vec3& w = sink_.frames.back().wrist();
  const core::Vec3 center{w.x() + 0.2, w.y(), w.z()};  // 0.2 m from the wrist along x
  ASSERT_TRUE(set_object(center, 0.0).ok());
  std::size_t from = sink_.predictions.size();
  feed(6);
  const std::vector<v1::Zone> plain = zones_since(from);
  ASSERT_GE(plain.size(), 4u) << "no predictions: the frames were stale or the tree did not answer";
  for (v1::Zone z : plain) EXPECT_EQ(z, v1::ZONE_FAR);

  ASSERT_TRUE(set_object(center, 0.25).ok());  // half edge 0.03 + 0.25 > 0.2
  from = sink_.predictions.size();
  feed(6);
  const std::vector<v1::Zone> grown = zones_since(from);
  ASSERT_GE(grown.size(), 4u);
  for (v1::Zone z : grown) EXPECT_EQ(z, v1::ZONE_INSIDE);

  ASSERT_TRUE(set_object(center, 0.14).ok());  // near: 1.5 × (0.03 + 0.14) = 0.255 > 0.2 > 0.17
  from = sink_.predictions.size();
  feed(6);
  for (v1::Zone z : zones_since(from)) EXPECT_EQ(z, v1::ZONE_NEAR);

  v1::ServerStatus status;
  pipeline_->fill_status(status);
  EXPECT_EQ(status.object_margin_m(), 0.14);
}

TEST_F(PipelineObjectMargin, ANegativeOrNonFiniteMarginIsRefusedNamingTheField) {
  const v1::Reply negative = set_object({0.1, -0.4, 1.15}, -0.01);
  ASSERT_TRUE(negative.has_error());
  EXPECT_EQ(negative.error().code(), v1::ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(negative.error().message(), "set_object.margin_m: must be >= 0 m");
  const v1::Reply nan = set_object({0.1, -0.4, 1.15}, std::numeric_limits<double>::quiet_NaN());
  ASSERT_TRUE(nan.has_error());
  EXPECT_EQ(nan.error().message(), "set_object.margin_m: must be a finite number");
  v1::ServerStatus status;
  pipeline_->fill_status(status);
  EXPECT_EQ(status.object_name(), "") << "a refused object is not set";
}

// SessionStart's object_margin_m: refused when negative, else the matcher's object and the recorded session carry it.
TEST_F(PipelineObjectMargin, SessionStartsMarginGoesToTheMatcherAndTheManifest) {
  const fs::path clips = fs::temp_directory_path() / ("graspd-object-margin-clips-" + std::to_string(::getpid()));
  fs::remove_all(clips);
  RecordingHostOptions o;
  o.clips_dir = clips.string();
  o.subject = subject_;
  RecordingHost host(sink_, *pipeline_, o);
  v1::ClientMessage m;
  auto* s = m.mutable_session_start();
  s->set_object("handle");
  s->set_session_id("margin");
  s->mutable_object_center()->set_x(0.1), s->mutable_object_center()->set_y(-0.4), s->mutable_object_center()->set_z(1.1);
  s->mutable_object_size()->set_x(0.025), s->mutable_object_size()->set_y(0.025), s->mutable_object_size()->set_z(0.15);
  s->set_object_margin_m(-0.1);
  v1::Reply bad;
  host.handle(m, bad);
  ASSERT_TRUE(bad.has_error());
  EXPECT_EQ(bad.error().message(), "session_start.object_margin_m: must be >= 0 m");
  s->set_object_margin_m(0.10);
  v1::Reply ok;
  host.handle(m, ok);
  ASSERT_TRUE(ok.ok()) << ok.error().message();
  v1::ServerStatus status;
  host.fill_status(status);
  EXPECT_EQ(status.object_name(), "handle");
  EXPECT_EQ(status.object_margin_m(), 0.10);
  EXPECT_EQ(status.session().object_margin_m(), 0.10);
  auto manifest = recorder::load_manifest((clips / "margin").string());
  ASSERT_TRUE(manifest) << manifest.error().message;
  EXPECT_EQ(manifest->object_margin_m, 0.10);
  v1::ClientMessage abort;
  abort.mutable_abort_session();
  v1::Reply aborted;
  host.handle(abort, aborted);
  fs::remove_all(clips);
}

}  // namespace
}  // namespace graspd::capture
