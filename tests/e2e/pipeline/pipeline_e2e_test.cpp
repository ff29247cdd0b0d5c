// graspd end to end over ptys and a Unix socket: the simulated subject's emulated glove and exoskeleton → the
// device manager → fusion → the live matcher → subscribers. Predictions equal `graspctl match` on the queries
// rebuilt from the fused frames the daemon published; an unplugged device is reported and reconnected in 2 s.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "daemon_harness.hpp"
#include "matcher/live_matcher.hpp"
#include "matcher/tag_io.hpp"

namespace graspd::e2e {
namespace {

namespace v1 = graspd::v1;
using core::Nanos;

// The simulated object's box. The end effector is the wrist, which stops about 0.12 m from the centre of the
// 6 cm object, so a box of the object's size would leave every frame in zone far; the tests tell the daemon a
// box big enough that the reach crosses far, near and inside, so all three are compared.
matcher::ObjectBox object_of(const RunningRig&) {
  const auto& o = drivers::sim::TrialSpec{}.object;
  return {o.center_m, {0.26, 0.26, 0.30}};
}

void set_object_and_tree(const std::string& address, const matcher::ObjectBox& box, const std::string& tree) {
  auto c = daemon::Client::connect(address);
  ASSERT_TRUE(c.ok()) << c.error().message;
  v1::ClientMessage set;
  set.mutable_set_object()->set_name("box");
  auto* ce = set.mutable_set_object()->mutable_center();
  ce->set_x(box.center_m.x), ce->set_y(box.center_m.y), ce->set_z(box.center_m.z);
  auto* sz = set.mutable_set_object()->mutable_size();
  sz->set_x(box.size_m.x), sz->set_y(box.size_m.y), sz->set_z(box.size_m.z);
  auto r = c->request(set);
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_TRUE(r->reply().ok()) << r->reply().error().message();
  v1::ClientMessage load;
  load.mutable_load_tree()->set_path(tree);
  r = c->request(load);
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_TRUE(r->reply().ok()) << r->reply().error().message();
}

struct Collected {
  std::vector<v1::Prediction> predictions;
  std::vector<v1::FusedFrame> frames;
  std::vector<v1::DeviceStatus> statuses;
  std::vector<Nanos> received_ns;  // per prediction
};

// Reads until `done` says so or the deadline passes.
template <class Done>
void collect(daemon::Client& c, Collected& out, Nanos budget_ns, Done done) {
  const Nanos end = core::monotonic_now_ns() + budget_ns;
  while (core::monotonic_now_ns() < end && !done(out)) {
    auto m = c.read(50 * core::kNsPerMs);
    if (!m) {
      ASSERT_EQ(m.error().code, ETIMEDOUT) << m.error().message;
      continue;
    }
    if (m->has_prediction()) {
      out.predictions.push_back(m->prediction());
      out.received_ns.push_back(core::monotonic_now_ns());
    }
    if (m->has_fused_frame()) out.frames.push_back(m->fused_frame());
    if (m->has_device_status()) out.statuses.push_back(m->device_status());
  }
}

Nanos percentile(std::vector<Nanos> v, double q) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

// graspd on the simulated subject with `options`; the predictions received and, for each, `graspctl match`'s
// answer to the query rebuilt from the fused frames the daemon published (this frame and the one before it).
struct Compared {
  Collected got;
  std::vector<const v1::Prediction*> asked;
  std::vector<matcher::AnswerLine> answers;
  std::vector<Nanos> published_ns;  // per received prediction
};

void run_against_match(const capture::PipelineOptions& options, const std::string& name, Compared& out) {
  const std::string tree = simulated_tree();
  ASSERT_FALSE(tree.empty());
  const auto dir = fresh_dir(name);
  const core::Subject subject = fixture_subject("S01.toml");
  Daemon d(dir, subject, options);
  RunningRig rig(subject, 11);
  d.plug(rig);
  const matcher::ObjectBox box = object_of(rig);
  daemon::Client sub = subscribe(d.address(), {v1::STREAM_PREDICTIONS, v1::STREAM_FUSED_FRAMES});
  set_object_and_tree(d.address(), box, tree);
  Collected& got = out.got;
  collect(sub, got, 20 * core::kNsPerSec, [](const Collected& c) { return c.predictions.size() >= 300; });
  ASSERT_GE(got.predictions.size(), 300u) << "frames: " << got.frames.size();
  for (const v1::Prediction& p : got.predictions) {
    auto published = d.timing().published_ns(p.sequence());
    ASSERT_TRUE(published.has_value());
    out.published_ns.push_back(*published);
  }
  std::map<Nanos, std::size_t> frame_at;
  for (std::size_t i = 0; i < got.frames.size(); ++i) {
    ASSERT_EQ(got.frames[i].dropped_before(), 0u);
    frame_at[got.frames[i].t_ns()] = i;
  }
  const auto queries = dir / "queries.jsonl";
  std::ofstream q(queries);
  for (const v1::Prediction& p : got.predictions) {
    auto it = frame_at.find(p.t_ns());
    if (it == frame_at.end() || it->second == 0) continue;  // its frame came before the subscription
    const v1::FusedFrame& f = got.frames[it->second];
    q << matcher::format_query_line(capture::fused_frame_query(&got.frames[it->second - 1], f, box)) << "\n";
    out.asked.push_back(&p);
  }
  q.close();
  ASSERT_GE(out.asked.size(), 250u);
  std::istringstream answers(run(graspctl() + " match --tree " + tree + " " + queries.string()));
  std::string line;
  while (std::getline(answers, line)) {
    auto a = matcher::parse_answer_line(line);
    ASSERT_TRUE(a.ok()) << a.error().message;
    out.answers.push_back(*a);
  }
  ASSERT_EQ(out.answers.size(), out.asked.size()) << "graspctl match: one answer per query";
}

TEST(PipelineE2E, PredictionsEqualGraspctlMatchOnThePublishedFrames) {
  capture::PipelineOptions options;
  options.live.switch_margin = -1.0;  // no hysteresis: every prediction is the query's answer
  Compared c;
  run_against_match(options, "match", c);
  if (HasFatalFailure()) return;
  std::map<std::string, int> zones;
  for (std::size_t i = 0; i < c.asked.size(); ++i) {
    const v1::Prediction* p = c.asked[i];
    const matcher::AnswerLine& a = c.answers[i];
    EXPECT_EQ(p->tag().clip(), a.clip) << "prediction " << p->sequence();
    EXPECT_EQ(p->tag().frame(), a.frame) << "prediction " << p->sequence();
    EXPECT_NEAR(p->distance(), a.distance, 1e-9 * std::max(1.0, a.distance));
    EXPECT_EQ(p->fallback(), a.fallback);
    EXPECT_EQ(static_cast<int>(p->zone()) - 1, static_cast<int>(a.zone));
    ++zones[std::string(matcher::zone_name(a.zone))];
  }
  EXPECT_GE(zones.size(), 2u) << "the subject's reaches should cross zones";

  std::vector<Nanos> lat, end_to_end;
  for (std::size_t i = 0; i < c.got.predictions.size(); ++i) {
    const v1::Prediction& p = c.got.predictions[i];
    lat.push_back(p.latency_ns());
    end_to_end.push_back(c.got.received_ns[i] - c.published_ns[i] + p.latency_ns());
    EXPECT_GT(p.latency_ns(), 0);
    // arrival_ns is on the host clock the subscriber reads: arrival, then publish, then receipt.
    EXPECT_GT(p.arrival_ns(), 0) << "prediction " << p.sequence();
    // latency_ns is taken just before the publish the harness stamps.
    EXPECT_LE(p.arrival_ns() + p.latency_ns(), c.published_ns[i]) << "prediction " << p.sequence();
  }
  std::printf("glove record arrival -> prediction published: p50 %.3f ms, p99 %.3f ms; arrival -> received by a "
              "subscriber: p50 %.3f ms, p99 %.3f ms (%zu predictions, 1 subscriber)\n",
              percentile(lat, 0.5) / 1e6, percentile(lat, 0.99) / 1e6, percentile(end_to_end, 0.5) / 1e6,
              percentile(end_to_end, 0.99) / 1e6, lat.size());
}

// A tree whose tags have contexts (built from clips) is served by the blend method: every prediction equals what
// matcher::LiveMatcher makes of the same fused frames in the same order (the chosen tag, the served hand, its cf).
TEST(PipelineE2E, ABlendTreeIsServedAsTheLiveMatcherBlendsThePublishedFrames) {
  const std::string tree_path = simulated_blend_tree();
  ASSERT_FALSE(tree_path.empty());
  auto loaded = matcher::MoveTree::load(tree_path, matcher::Verify::full);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  ASSERT_EQ(loaded->params().method, matcher::MatchMethod::blend);
  auto tree = std::make_shared<const matcher::MoveTree>(std::move(*loaded));
  const auto dir = fresh_dir("blend");
  const core::Subject subject = fixture_subject("S01.toml");
  capture::PipelineOptions options;
  Daemon d(dir, subject, options);
  RunningRig rig(subject, 11);
  d.plug(rig);
  const matcher::ObjectBox box = object_of(rig);
  daemon::Client sub = subscribe(d.address(), {v1::STREAM_PREDICTIONS, v1::STREAM_FUSED_FRAMES});
  set_object_and_tree(d.address(), box, tree_path);
  Collected got;
  collect(sub, got, 20 * core::kNsPerSec, [](const Collected& c) { return c.predictions.size() >= 200; });
  ASSERT_GE(got.predictions.size(), 200u);
  std::map<Nanos, std::size_t> frame_at;
  for (std::size_t i = 0; i < got.frames.size(); ++i) frame_at[got.frames[i].t_ns()] = i;
  matcher::LiveMatcher live(tree, options.live);
  std::size_t compared = 0, blended = 0;
  for (const v1::Prediction& p : got.predictions) {
    auto it = frame_at.find(p.t_ns());
    if (it == frame_at.end()) break;  // its frame is published after it, and the reading stopped in between
    const v1::FusedFrame* previous = it->second > 0 ? &got.frames[it->second - 1] : nullptr;
    const matcher::MatchQuery q = capture::fused_frame_query(previous, got.frames[it->second], box);
    const matcher::Prediction want = live.update({q.arm, q.effector_m, q.object, p.t_ns()});
    ASSERT_TRUE(want.valid) << want.error;
    EXPECT_EQ(want.method, matcher::MatchMethod::blend);
    EXPECT_EQ(p.tag().clip(), want.clip) << "prediction " << p.sequence();
    EXPECT_EQ(p.tag().frame(), want.frame) << "prediction " << p.sequence();
    EXPECT_NEAR(p.cf(), want.cf, 1e-12) << "prediction " << p.sequence();
    ASSERT_EQ(static_cast<std::size_t>(p.chosen().angles_rad_size()), want.handshape.angles_rad.size());
    for (int j = 0; j < p.chosen().angles_rad_size(); ++j) {
      EXPECT_NEAR(p.chosen().angles_rad(j), want.handshape.angles_rad[static_cast<std::size_t>(j)], 1e-12);
    }
    blended += want.blended_tags > 1 ? 1 : 0;
    ++compared;
  }
  EXPECT_GE(compared + 3, got.predictions.size()) << "every prediction but the last few is compared";
  EXPECT_GT(blended, compared / 2) << "the served hands are blends of several tags";
}

// With the default hysteresis the daemon may keep its tag while another is nearer by less than the margin: every
// prediction is in the answer's zone, within the margin of its distance, and the choice changes no more often.
TEST(PipelineE2E, WithHysteresisPredictionsStayWithinTheMarginOfGraspctlMatch) {
  capture::PipelineOptions options;
  const double margin = options.live.switch_margin;
  ASSERT_GT(margin, 0.0);
  Compared c;
  run_against_match(options, "hysteresis", c);
  if (HasFatalFailure()) return;
  std::size_t kept = 0, changes = 0, answer_changes = 0;
  for (std::size_t i = 0; i < c.asked.size(); ++i) {
    const v1::Prediction* p = c.asked[i];
    const matcher::AnswerLine& a = c.answers[i];
    EXPECT_EQ(static_cast<int>(p->zone()) - 1, static_cast<int>(a.zone));
    EXPECT_LE(p->distance(), a.distance + margin + 1e-12) << "prediction " << p->sequence();
    EXPECT_GE(p->distance(), a.distance - 1e-12) << "the answer is the nearest";
    kept += (p->tag().clip() != a.clip || p->tag().frame() != a.frame);
    if (i > 0) {
      changes += (p->tag().clip() != c.asked[i - 1]->tag().clip() || p->tag().frame() != c.asked[i - 1]->tag().frame());
      answer_changes += (a.clip != c.answers[i - 1].clip || a.frame != c.answers[i - 1].frame);
    }
  }
  EXPECT_LE(changes, answer_changes);
  std::printf("hysteresis kept an earlier tag on %zu of %zu frames; choice changes %zu vs %zu without\n", kept,
              c.asked.size(), changes, answer_changes);
}

TEST(PipelineE2E, UnpluggedDevicesAreReportedAndReconnectWithinTwoSeconds) {
  const std::string tree = simulated_tree();
  ASSERT_FALSE(tree.empty());
  const auto dir = fresh_dir("replug");
  const core::Subject subject = fixture_subject("S01.toml");
  Daemon d(dir, subject, {});
  auto rig = std::make_unique<RunningRig>(subject, 3);
  d.plug(*rig);
  daemon::Client sub = subscribe(d.address(), {v1::STREAM_PREDICTIONS, v1::STREAM_DEVICE_STATUS});
  set_object_and_tree(d.address(), object_of(*rig), tree);
  auto state_of = [](const Collected& c, const std::string& dev) {
    for (auto it = c.statuses.rbegin(); it != c.statuses.rend(); ++it) {
      if (it->device() == dev) return it->state();
    }
    return v1::DEVICE_STATE_UNSPECIFIED;
  };
  auto both = [&](v1::DeviceState s) {
    return [&, s](const Collected& c) { return state_of(c, "glove") == s && state_of(c, "exo") == s; };
  };
  Collected before;
  collect(sub, before, 10 * core::kNsPerSec, [&](const Collected& c) {
    return both(v1::DEVICE_STATE_CONNECTED)(c) && c.predictions.size() >= 20;
  });
  ASSERT_GE(before.predictions.size(), 20u);

  d.unplug();   // the links go first, as udev removes them
  rig.reset();  // unplug: both ptys close
  Collected unplugged;
  collect(sub, unplugged, 5 * core::kNsPerSec, [&](const Collected& c) {
    bool glove_lost = false, exo_lost = false;
    for (const auto& s : c.statuses) {
      glove_lost |= s.device() == "glove" && s.state() == v1::DEVICE_STATE_LOST;
      exo_lost |= s.device() == "exo" && s.state() == v1::DEVICE_STATE_LOST;
    }
    return glove_lost && exo_lost;
  });
  for (const char* dev : {"glove", "exo"}) {
    EXPECT_TRUE(std::any_of(unplugged.statuses.begin(), unplugged.statuses.end(), [&](const v1::DeviceStatus& s) {
      return s.device() == dev && s.state() == v1::DEVICE_STATE_LOST;
    })) << dev << " was not reported lost";
  }

  // Replugged after the glove driver's own reconnects (3, 0.7 s of back-off) gave up, so the device manager makes
  // a new driver: the counts must still span the replug.
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  rig = std::make_unique<RunningRig>(subject, 4);  // replug (new ptys, the symlinks follow as udev's would)
  d.plug(*rig);
  const Nanos replugged = core::monotonic_now_ns();
  Collected after;
  collect(sub, after, 5 * core::kNsPerSec, both(v1::DEVICE_STATE_CONNECTED));
  const Nanos took = core::monotonic_now_ns() - replugged;
  ASSERT_TRUE(both(v1::DEVICE_STATE_CONNECTED)(after)) << "not reconnected within 5 s";
  EXPECT_LE(took, 2 * core::kNsPerSec) << "reconnect took " << took / 1e6 << " ms";
  std::printf("reconnected %.0f ms after the replug\n", took / 1e6);
  Collected resumed;
  collect(sub, resumed, 5 * core::kNsPerSec, [](const Collected& c) { return c.predictions.size() >= 20; });
  EXPECT_GE(resumed.predictions.size(), 20u) << "predictions did not resume";
  // The counts span the replug: at least one reconnect, and the samples go on from where they were.
  const auto last_health = [](const Collected& c, const std::string& dev) {
    for (auto it = c.statuses.rbegin(); it != c.statuses.rend(); ++it) {
      if (it->device() == dev && it->has_health()) return it->health();
    }
    return v1::DeviceHealth{};
  };
  for (const char* dev : {"glove", "exo"}) {
    const v1::DeviceHealth was = last_health(unplugged, dev);  // as it was lost
    ASSERT_GT(was.samples(), 0u) << dev;
    Collected now;
    collect(sub, now, 3 * core::kNsPerSec, [&](const Collected& c) { return last_health(c, dev).samples() > 0; });
    const v1::DeviceHealth is = last_health(now, dev);
    EXPECT_GE(is.reconnects(), was.reconnects() + 1) << dev;
    EXPECT_GT(is.samples(), was.samples()) << dev << ": the sample count started again after the replug";
  }
}

}  // namespace
}  // namespace graspd::e2e

namespace graspd::e2e {
namespace {

std::size_t count_lines_with(const std::string& text, const std::string& needle) {
  std::istringstream in(text);
  std::size_t n = 0;
  for (std::string line; std::getline(in, line);) n += line.find(needle) != std::string::npos;
  return n;
}

// graspctl object set, tree load, status and watch (JSON lines and plain lines) against the running daemon.
TEST(GraspctlDaemonCommands, SetTheObjectLoadTheTreeAndWatchPredictions) {
  const std::string tree = simulated_tree();
  ASSERT_FALSE(tree.empty());
  const auto dir = fresh_dir("graspctl");
  const core::Subject subject = fixture_subject("S01.toml");
  Daemon d(dir, subject, {});
  RunningRig rig(subject, 5);
  d.plug(rig);
  const std::string sock = " --socket " + (dir / "graspd.sock").string();
  const std::string before = run(graspctl() + " watch --seconds 0.5" + sock);
  EXPECT_EQ(count_lines_with(before, "zone "), 0u) << "no tree and no object: no predictions";
  // The 6 × 6 × 10 cm object with a 0.10 m grasp margin: the zones of the 0.26 × 0.26 × 0.30 box.
  EXPECT_NE(run(graspctl() + " object set --name cup --center 0.12,-0.40,1.15 --size 0.06,0.06,0.10 --margin 0.10" +
                sock)
                .find("object cup set"),
            std::string::npos);
  const std::string loaded = run(graspctl() + " tree load" + sock + " " + tree);
  EXPECT_NE(loaded.find(d.pipeline().tree_version()), std::string::npos) << loaded;
  const std::string json = run(graspctl() + " watch --json --seconds 1.5" + sock);
  EXPECT_GE(count_lines_with(json, R"({"prediction":)"), 60u) << json.substr(0, 400);
  const std::string plain = run(graspctl() + " watch --seconds 1" + sock);
  EXPECT_GE(count_lines_with(plain, "latency"), 40u) << plain.substr(0, 400);
  const std::string status = run(graspctl() + " status --json" + sock);
  EXPECT_NE(status.find(R"("object_name":"cup")"), std::string::npos) << status;
  EXPECT_NE(status.find(R"("object_margin_m":0.1)"), std::string::npos) << status;
  EXPECT_NE(status.find(d.pipeline().tree_version()), std::string::npos) << status;
  const std::string plain_status = run(graspctl() + " status" + sock);
  EXPECT_EQ(count_lines_with(plain_status, "connected"), 2u);
  EXPECT_NE(plain_status.find("object cup (margin 0.1 m)"), std::string::npos) << plain_status;
  // Each device's health carries the arrival-to-pipeline latency of its last health period (> 0, well under the
  // 8 ms frame period on this path).
  std::istringstream lines(plain_status);
  std::size_t with_latency = 0;
  for (std::string line; std::getline(lines, line);) {
    const auto at = line.find("latency ");
    if (line.rfind("device ", 0) != 0 || at == std::string::npos) continue;
    const double ms = std::stod(line.substr(at + 8));
    EXPECT_GT(ms, 0.0) << line;
    EXPECT_LT(ms, 8.0) << line;
    ++with_latency;
  }
  EXPECT_EQ(with_latency, 2u) << plain_status;
  EXPECT_NE(status.find("latency_max_ns"), std::string::npos) << status;
  // A tree that does not exist is refused with the path named, and the loaded one stays.
  const std::string refused = run(graspctl() + " tree load" + sock + " /nonexistent.gmt 2>&1 || true");
  EXPECT_NE(refused.find("/nonexistent.gmt"), std::string::npos) << refused;
  EXPECT_FALSE(d.pipeline().tree_version().empty());
}

}  // namespace
}  // namespace graspd::e2e
