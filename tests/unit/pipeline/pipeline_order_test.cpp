// The order in which the pipeline publishes: a frame's prediction before the frame, so that serialising and
// fanning out the fused frame never delays the prediction it leads to.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "core/subject.hpp"
#include "core/time.hpp"
#include "capture/pipeline.hpp"
#include "matcher/move_tree.hpp"
#include "matcher/synthetic.hpp"
#include "tests/support/fixture_subject.hpp"
#include "tests/support/pipeline_feed.hpp"

namespace graspd::capture {
namespace {

namespace fs = std::filesystem;
namespace v1 = graspd::v1;

// Each event as it is published: 'P' with the prediction's frame time, 'F' with the frame's.
struct OrderSink final : EventSink {
  std::vector<std::pair<char, core::Nanos>> events;
  void publish(const v1::Prediction& p) override { events.emplace_back('P', p.t_ns()); }
  void publish(const v1::FusedFrame& f) override { events.emplace_back('F', f.t_ns()); }
  void publish(const v1::DeviceStatus&) override {}
  void publish(const v1::SessionEvent&) override {}
};

TEST(PipelineOrder, AFramesPredictionIsPublishedBeforeTheFrame) {
  const fs::path tree = fs::temp_directory_path() / ("graspd-pipeline-order-" + std::to_string(::getpid()) + ".gmt");
  auto built = matcher::MoveTree::build(matcher::synthetic_tags(500, 3));
  ASSERT_TRUE(built.ok()) << built.error().message;
  ASSERT_TRUE(built->save(tree.string()).ok());

  const core::Subject subject = graspd::testing::load_fixture_subject("S01.toml");
  OrderSink sink;
  auto pipeline = Pipeline::create(sink, subject);
  ASSERT_TRUE(pipeline.ok()) << pipeline.error().message;
  Pipeline& p = **pipeline;
  ASSERT_TRUE(p.load_tree(tree.string()).ok());
  p.set_object("box", matcher::ObjectBox{{0.1, -0.4, 1.15}, {0.06, 0.06, 0.12}});

  const core::Nanos t0 = core::monotonic_now_ns();
  for (int i = 0; i < 5; ++i) graspd::testing::feed_step(p, subject, t0, i, static_cast<std::uint16_t>(2048 + 20 * i));
  fs::remove(tree);

  ASSERT_GE(p.stats().predictions, 3u) << "no predictions: the frames were stale or the tree did not answer";
  std::size_t checked = 0;
  for (std::size_t i = 0; i < sink.events.size(); ++i) {
    if (sink.events[i].first != 'P') continue;
    ASSERT_LT(i + 1, sink.events.size()) << "prediction " << i << " has no frame after it";
    EXPECT_EQ(sink.events[i + 1].first, 'F') << "event " << i + 1;
    EXPECT_EQ(sink.events[i + 1].second, sink.events[i].second) << "the frame after a prediction is its own";
    ++checked;
  }
  EXPECT_EQ(checked, p.stats().predictions);
}

}  // namespace
}  // namespace graspd::capture
