// Leave-one-out evaluation: folds, training tags, the three methods over each held-out clip, the metrics.
#include "matcher/eval.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <set>

#include "core/rotation.hpp"
#include "matcher/baseline.hpp"
#include "matcher/context.hpp"
#include "matcher/eval_pose.hpp"

namespace graspd::matcher {

std::string_view holdout_name(Holdout h) {
  switch (h) {
    case Holdout::trial: return "trial";
    case Holdout::subject: return "subject";
    case Holdout::sequence: return "sequence";
    case Holdout::object: return "object";
  }
  return "trial";
}

std::optional<Holdout> holdout_from_name(std::string_view name) {
  for (Holdout h : {Holdout::trial, Holdout::subject, Holdout::sequence, Holdout::object}) {
    if (name == holdout_name(h)) return h;
  }
  return std::nullopt;
}

bool has_choice(Method m) { return m == Method::move_tree || m == Method::nearest || m == Method::blend; }

std::string_view method_name(Method m) {
  switch (m) {
    case Method::move_tree: return "move-tree";
    case Method::nearest: return "nearest-neighbour";
    case Method::distance: return "distance-only";
    case Method::blend: return "blend";
    case Method::mean: return "mean-hand";
    case Method::oracle: return "oracle";
  }
  return "move-tree";
}

std::string_view path_name(Path p) {
  switch (p) {
    case Path::main: return "main";
    case Path::no_tag_within_tau: return "no-tag-within-tau";
    case Path::band_empty: return "cf-band-empty";
  }
  return "main";
}

std::string_view band_call_name(BandCall b) {
  return b == BandCall::nearest_in_band ? "nn-in-band" : "nn-outside-band";
}

std::vector<Fold> make_folds(std::span<const EvalClip> clips, Holdout holdout) {
  std::vector<Fold> folds;
  if (holdout == Holdout::trial) {
    for (std::size_t i = 0; i < clips.size(); ++i) {
      Fold f;
      f.held_out = {i};
      for (std::size_t j = 0; j < clips.size(); ++j) {
        if (j != i) f.training.push_back(j);
      }
      folds.push_back(std::move(f));
    }
    return folds;
  }
  if (holdout == Holdout::sequence) return make_folds(clips, Holdout::trial);
  auto key = [holdout](const EvalClip& c) -> const std::string& {
    return holdout == Holdout::object ? c.object_name : c.subject;
  };
  std::set<std::string> groups;
  for (const EvalClip& c : clips) groups.insert(key(c));
  for (const std::string& g : groups) {
    Fold f;
    for (std::size_t j = 0; j < clips.size(); ++j) (key(clips[j]) == g ? f.held_out : f.training).push_back(j);
    folds.push_back(std::move(f));
  }
  return folds;
}

std::vector<Tag> fold_tags(std::span<const EvalClip> clips, const Fold& fold, std::uint32_t interval,
                           std::vector<double>* distance_m) {
  std::vector<Tag> tags;
  if (distance_m) distance_m->clear();
  const std::size_t step = std::max<std::uint32_t>(interval, 1);
  for (std::size_t c : fold.training) {
    const EvalClip& clip = clips[c];
    for (std::size_t i = 0; i + 1 < clip.frames.size(); i += step) {
      const EvalFrame& f = clip.frames[i];
      if (f.stale || clip.frames[i + 1].stale) continue;
      const EvalFrame& next = clip.frames[i + 1];
      Tag t{clip.id, static_cast<std::int64_t>(i), f.components ? *f.components : arm_components(f.arm, next.arm), f.cf,
            Handshape{f.angles_rad, std::nullopt},
            context_between(f.arm.wrist_m, next.arm.wrist_m, next.t_ns - f.t_ns, clip.object)};
      tags.push_back(std::move(t));
      if (distance_m) distance_m->push_back(box_distance(f.arm.wrist_m, grown_box(clip.object)));
    }
  }
  return tags;
}

std::array<core::Vec3, 5> palm_fingertips(const std::array<core::Vec3, kKeypoints>& k) {
  const core::Vec3 origin = (k[5] + k[6] + k[7]) * (1.0 / 3.0);
  const core::Vec3 x = core::unit_or_zero(k[6] - k[5]);
  const core::Vec3 z = core::unit_or_zero(core::cross(x, k[7] - k[5]));
  const core::Vec3 y = core::cross(z, x);
  std::array<core::Vec3, 5> out;
  for (int i = 0; i < 5; ++i) {
    const core::Vec3 d = k[i] - origin;
    out[i] = {core::dot(d, x), core::dot(d, y), core::dot(d, z)};
  }
  return out;
}

FrameError frame_error(std::span<const double> predicted_rad, const EvalFrame& recorded, const EvalSubject& subject,
                       const core::WristFrame& wrist, double predicted_cf,
                       const std::optional<std::array<core::Vec3, 5>>& predicted_palm_tips) {
  FrameError e;
  const std::size_t n = std::min(predicted_rad.size(), recorded.angles_rad.size());
  for (std::size_t j = 0; j < n; ++j) e.joint_angle_deg += std::abs(predicted_rad[j] - recorded.angles_rad[j]);
  e.joint_angle_deg = n ? core::rad_to_deg(e.joint_angle_deg / static_cast<double>(n)) : 0.0;
  if (!subject.model) {
    e.cf_error = std::abs(predicted_cf - recorded.cf);
    if (predicted_palm_tips && recorded.has_keypoints) {
      const std::array<core::Vec3, 5> rec = palm_fingertips(recorded.keypoints_m);
      double tip = 0.0;
      for (int i = 0; i < 5; ++i) tip += core::distance((*predicted_palm_tips)[i], rec[i]);
      e.fingertip_mm = 1000.0 * tip / 5.0;
    }
    return e;
  }
  const core::Handshape shape = core::expand_to_22(predicted_rad);
  const core::HandKeypoints k = core::hand_keypoints(shape, subject.model->hand_m(), wrist);
  double tip = 0.0;
  for (std::size_t i = 0; i < core::kFingers; ++i) tip += core::distance(k.fingertips[i], recorded.keypoints_m[i]);
  e.fingertip_mm = 1000.0 * tip / static_cast<double>(core::kFingers);
  e.cf_error = std::abs(subject.model->convergence_factor(shape) - recorded.cf);
  return e;
}

namespace {

// One method at one scored frame.
struct Step {
  FrameError error;
  bool changed = false, clip_changed = false, fallback = false, no_tag_within_tau = false;
  std::optional<double> jerk, recorded_jerk;  // rad/s³, when the frame ends four consecutive scored frames
};

struct Sums {
  std::size_t frames = 0, changes = 0, clip_changes = 0, fallbacks = 0, no_tag = 0, tip_frames = 0, jerk_frames = 0;
  double angle = 0, tip = 0, cf = 0, seconds = 0, jerk = 0, recorded_jerk = 0;
  void add(const Step& s, double dt_s) {
    ++frames;
    angle += s.error.joint_angle_deg;
    if (s.error.fingertip_mm) {
      tip += *s.error.fingertip_mm;
      ++tip_frames;
    }
    if (s.jerk && s.recorded_jerk) {
      jerk += *s.jerk;
      recorded_jerk += *s.recorded_jerk;
      ++jerk_frames;
    }
    cf += s.error.cf_error;
    seconds += dt_s;
    changes += s.changed ? 1 : 0;
    clip_changes += s.clip_changed ? 1 : 0;
    fallbacks += s.fallback ? 1 : 0;
    no_tag += s.no_tag_within_tau ? 1 : 0;
  }
  Metrics mean(bool has_choice) const {
    Metrics m;
    m.frames = frames;
    m.seconds = seconds;
    m.changes = changes;
    m.clip_changes = clip_changes;
    m.fallback_frames = fallbacks;
    m.no_tag_within_tau_frames = no_tag;
    if (frames == 0) return m;
    const double n = static_cast<double>(frames);
    m.joint_angle_deg = angle / n;
    m.fingertip_frames = tip_frames;
    m.fingertip_mm = tip_frames ? tip / static_cast<double>(tip_frames) : 0.0;
    m.jerk_frames = jerk_frames;
    if (jerk_frames) {
      m.jerk_rad_s3 = jerk / static_cast<double>(jerk_frames);
      m.recorded_jerk_rad_s3 = recorded_jerk / static_cast<double>(jerk_frames);
    }
    m.cf_error = cf / n;
    if (has_choice && seconds > 0) {
      m.flicker_per_s = static_cast<double>(changes) / seconds;
      m.clip_flicker_per_s = static_cast<double>(clip_changes) / seconds;
    }
    return m;
  }
};

// [method][zone], zone kZoneCount = all frames.
using Table = std::array<std::array<Sums, kZoneCount + 1>, kMethodCount>;

struct FoldModels {
  std::shared_ptr<const MoveTree> tree, nearest, blend;
  DistanceHand distance;
  std::vector<double> mean_hand;
  double mean_cf = 0.0;
  std::vector<Tag> tags;  // the training tags (the oracle searches their hands)
  // palm_fingertips of the training tags whose frame has keypoints, by (clip, frame); their mean
  std::map<std::pair<std::string, std::int64_t>, std::array<core::Vec3, 5>> palm_tips;
  std::optional<std::array<core::Vec3, 5>> mean_palm_tips;

  const std::array<core::Vec3, 5>* tips_of(std::string_view clip, std::int64_t frame) const {
    const auto it = palm_tips.find({std::string(clip), frame});
    return it == palm_tips.end() ? nullptr : &it->second;
  }
  // The weighted palm fingertips of the tags a method served (none when a tag has no keypoints).
  std::optional<std::array<core::Vec3, 5>> served_tips(const MoveTree& tree, const Prediction& p) const {
    if (palm_tips.empty() || p.served_tags.empty()) return std::nullopt;
    std::array<core::Vec3, 5> sum{};
    for (const auto& [index, w] : p.served_tags) {
      const auto* t = tips_of(tree.clip(index), tree.frame(index));
      if (!t) return std::nullopt;
      for (int i = 0; i < 5; ++i) sum[i] += (*t)[i] * w;
    }
    return sum;
  }
};

// Jerk of the last four values of a scored run: |x3 − 3·x2 + 3·x1 − x0| / dt³, mean over joints, dt the mean step.
class JerkTrack {
 public:
  void reset() { n_ = 0; }
  std::optional<double> push(std::span<const double> x, core::Nanos t) {
    for (int i = 0; i < 3; ++i) {
      v_[i] = std::move(v_[i + 1]);
      t_[i] = t_[i + 1];
    }
    v_[3].assign(x.begin(), x.end());
    t_[3] = t;
    if (n_ < 4) ++n_;
    if (n_ < 4 || v_[0].size() != v_[3].size() || v_[3].empty()) return std::nullopt;
    const double dt = static_cast<double>(t_[3] - t_[0]) * 1e-9 / 3.0;
    if (!(dt > 0.0)) return std::nullopt;
    double sum = 0.0;
    for (std::size_t j = 0; j < v_[3].size(); ++j) {
      sum += std::abs(v_[3][j] - 3.0 * v_[2][j] + 3.0 * v_[1][j] - v_[0][j]);
    }
    return sum / static_cast<double>(v_[3].size()) / (dt * dt * dt);
  }

 private:
  std::array<std::vector<double>, 4> v_;
  std::array<core::Nanos, 4> t_{};
  int n_ = 0;
};

// The training tag whose hand is nearest the recorded one (mean |difference| over the joints).
const Tag* oracle_tag(const std::vector<Tag>& tags, std::span<const double> recorded) {
  const Tag* best = nullptr;
  double best_sum = std::numeric_limits<double>::infinity();
  for (const Tag& t : tags) {
    const std::size_t n = std::min(t.hand.angles_rad.size(), recorded.size());
    double sum = 0.0;
    for (std::size_t j = 0; j < n && sum < best_sum; ++j) sum += std::abs(t.hand.angles_rad[j] - recorded[j]);
    if (sum < best_sum) {
      best_sum = sum;
      best = &t;
    }
  }
  return best;
}

struct Totals {
  Table table;
  std::array<std::array<Sums, kPathCount>, kMethodCount> paths;
  std::array<std::array<Sums, kBandCallCount>, kMethodCount> band_calls;
  struct ObjectSums {
    std::array<Sums, kMethodCount> methods;
    std::size_t clips = 0;
  };
  std::map<std::string, ObjectSums> objects;  // by the clip header's object name
  std::size_t unscored = 0;
  double fit_rms_max = 0.0;
};

// Where a frame is counted: its recorded zone, the move tree's path, the clip's object.
struct Cell {
  Zone zone = Zone::far;
  Path path = Path::main;
  BandCall band_call = BandCall::nearest_in_band;
  std::array<Sums, kMethodCount>* object = nullptr;
};

void add(Totals& t, Method m, const Cell& cell, const Step& s, double dt_s) {
  const int k = static_cast<int>(m);
  t.table[k][static_cast<int>(cell.zone)].add(s, dt_s);
  t.table[k][kZoneCount].add(s, dt_s);
  t.paths[k][static_cast<int>(cell.path)].add(s, dt_s);
  t.band_calls[k][static_cast<int>(cell.band_call)].add(s, dt_s);
  (*cell.object)[k].add(s, dt_s);
}

Path path_of(const Prediction& tree, const Prediction& nearest) {
  if (!tree.fallback) return Path::main;
  return nearest.fallback ? Path::no_tag_within_tau : Path::band_empty;  // C1 is the same set in both trees
}

// The held-out clip in time order through every method, as graspd's pipeline feeds its live matcher.
void run_clip(const EvalClip& clip, const EvalSubject& subject, const FoldModels& models, const EvalOptions& o,
              Totals& totals) {
  LiveParams paper_live = o.live, blend_live = o.live;
  paper_live.method = MatchMethod::paper;
  blend_live.method = MatchMethod::blend;
  LiveMatcher tree(models.tree, paper_live), nearest(models.nearest, paper_live), blend(models.blend, blend_live);
  const EvalFrame* previous = nullptr;
  std::optional<core::Nanos> last_ns;
  std::array<std::string, kMethodCount> last_clip;
  std::array<JerkTrack, kMethodCount> jerk;
  JerkTrack recorded_jerk;
  Cell cell;
  Totals::ObjectSums& object = totals.objects[clip.object_name];
  cell.object = &object.methods;
  ++object.clips;
  for (const EvalFrame& f : clip.frames) {
    if (f.stale) {
      ++totals.unscored;
      previous = &f;
      for (JerkTrack& j : jerk) j.reset();
      recorded_jerk.reset();
      continue;
    }
    LiveInput in;
    in.arm = f.components ? *f.components
                          : arm_components_live(previous && !previous->stale ? previous->arm : f.arm, f.arm);
    in.effector_m = f.arm.wrist_m;
    in.object = clip.object;
    in.time_ns = f.t_ns;
    const Prediction a = tree.update(in), b = nearest.update(in), c = blend.update(in);
    cell.zone = classify_zone(f.arm.wrist_m, clip.object, o.tree.zones);
    cell.path = path_of(a, b);
    const bool outside = b.valid && band_gap(models.nearest->cf(b.tag), o.tree.bands.of(cell.zone)) > 0.0;
    cell.band_call = outside ? BandCall::nearest_outside_band : BandCall::nearest_in_band;
    FittedWrist wrist;
    if (subject.model) {
      wrist = fit_recorded_wrist(f.angles_rad, f.keypoints_m, subject.model->hand_m(), subject.hand);
      totals.fit_rms_max = std::max(totals.fit_rms_max, wrist.rms_m);
    }
    const double dt_s = last_ns ? static_cast<double>(f.t_ns - *last_ns) * 1e-9 : 0.0;
    const bool first = !last_ns;
    last_ns = f.t_ns;
    const std::optional<double> rec_jerk = recorded_jerk.push(f.angles_rad, f.t_ns);
    auto score = [&](Method m, std::span<const double> hand, double cf, Step s,
                     const std::optional<std::array<core::Vec3, 5>>& tips) {
      const int k = static_cast<int>(m);
      s.error = frame_error(hand, f, subject, wrist.frame, cf, tips);
      s.jerk = jerk[k].push(hand, f.t_ns);
      s.recorded_jerk = rec_jerk;
      add(totals, m, cell, s, dt_s);
    };
    auto live = [&](Method m, const Prediction& p, bool no_tag, const MoveTree& from) {
      std::string& last = last_clip[static_cast<int>(m)];
      Step s;
      s.changed = p.switched;
      s.clip_changed = !first && p.clip != last;
      s.fallback = p.fallback;
      s.no_tag_within_tau = no_tag;
      last = p.clip;
      score(m, p.blended.angles_rad, p.cf, s, models.served_tips(from, p));
    };
    live(Method::move_tree, a, cell.path == Path::no_tag_within_tau, *models.tree);
    live(Method::nearest, b, b.fallback, *models.nearest);
    live(Method::blend, c, false, *models.blend);
    const double d = box_distance(f.arm.wrist_m, grown_box(clip.object));
    score(Method::distance, models.distance.at(d), models.distance.cf_at(d), Step{}, std::nullopt);
    score(Method::mean, models.mean_hand, models.mean_cf, Step{}, models.mean_palm_tips);
    const Tag* best = oracle_tag(models.tags, f.angles_rad);
    const auto* best_tips = models.tips_of(best->clip, best->frame);
    score(Method::oracle, best->hand.angles_rad, best->cf, Step{},
          best_tips ? std::optional<std::array<core::Vec3, 5>>(*best_tips) : std::nullopt);
    previous = &f;
  }
}

// palm_tips: also the training frames' palm_fingertips (for subjects without a hand model).
core::Result<FoldModels> fold_models(std::span<const EvalClip> clips, const Fold& fold, const EvalOptions& o,
                                     std::size_t* tags_out, bool palm_tips) {
  std::vector<double> distance;
  std::vector<Tag> tags = fold_tags(clips, fold, o.interval, &distance);
  const EvalClip& first = clips[fold.held_out.front()];
  const std::string name = "fold holding out " + first.id +
                           (o.holdout == Holdout::subject ? " (subject " + first.subject + ")" : "") +
                           (o.holdout == Holdout::object ? " (object " + first.object_name + ")" : "");
  if (tags.empty()) return core::make_error(name + ": the training clips give no tags");
  *tags_out = tags.size();
  auto dh = DistanceHand::fit(tags, distance, o.baseline_fraction);
  if (!dh) return core::make_error(name + ": " + dh.error().message);
  TreeParams params = o.tree;
  params.interval = o.interval;
  params.method = MatchMethod::paper;
  auto nearest = MoveTree::build(tags, nearest_neighbour_params(params));
  if (!nearest) return core::make_error(name + ": " + nearest.error().message);
  auto tree = MoveTree::build(tags, params);
  if (!tree) return core::make_error(name + ": " + tree.error().message);
  params.method = MatchMethod::blend;
  auto blend = MoveTree::build(tags, params);
  if (!blend) return core::make_error(name + ": " + blend.error().message);
  FoldModels m{std::make_shared<const MoveTree>(std::move(*tree)), std::make_shared<const MoveTree>(std::move(*nearest)),
               std::make_shared<const MoveTree>(std::move(*blend)), std::move(*dh), {}, 0.0, {}, {}, std::nullopt};
  m.mean_hand.assign(tags.front().hand.angles_rad.size(), 0.0);
  for (const Tag& t : tags) {
    for (std::size_t j = 0; j < m.mean_hand.size(); ++j) m.mean_hand[j] += t.hand.angles_rad[j];
    m.mean_cf += t.cf;
  }
  for (double& v : m.mean_hand) v /= static_cast<double>(tags.size());
  m.mean_cf /= static_cast<double>(tags.size());
  for (std::size_t c : palm_tips ? fold.training : std::vector<std::size_t>{}) {
    const EvalClip& clip = clips[c];
    for (std::size_t i = 0; i < clip.frames.size(); ++i) {
      const EvalFrame& f = clip.frames[i];
      if (f.stale || !f.has_keypoints) continue;
      m.palm_tips[{clip.id, static_cast<std::int64_t>(i)}] = palm_fingertips(f.keypoints_m);
    }
  }
  if (!m.palm_tips.empty()) {
    std::array<core::Vec3, 5> mean{};
    std::size_t used = 0;
    for (const Tag& t : tags) {
      if (const auto* tips = m.tips_of(t.clip, t.frame)) {
        for (int i = 0; i < 5; ++i) mean[i] += (*tips)[i];
        ++used;
      }
    }
    if (used) {
      for (auto& v : mean) v = v * (1.0 / static_cast<double>(used));
      m.mean_palm_tips = mean;
    }
  }
  m.tags = std::move(tags);
  return m;
}

core::Status check_inputs(std::span<const EvalClip> clips, const EvalSubjects& subjects, Holdout holdout) {
  if (clips.size() < 2) return core::make_error("eval: leave-one-out needs at least two clips");
  std::set<std::string> ids;
  for (const EvalClip& c : clips) {
    if (subjects.find(c.subject) == subjects.end()) {
      return core::make_error("eval: clip " + c.id + ": no hand model for subject " + c.subject);
    }
    ids.insert(c.subject);
  }
  if (holdout == Holdout::subject && ids.size() < 2) {
    return core::make_error("eval: --holdout subject needs clips of at least two subjects");
  }
  if (holdout == Holdout::object) {
    std::set<std::string> objects;
    for (const EvalClip& c : clips) objects.insert(c.object_name);
    if (objects.size() < 2) return core::make_error("eval: --holdout object needs clips of at least two objects");
  }
  return core::Ok{};
}

}  // namespace

core::Result<EvalReport> evaluate(std::span<const EvalClip> clips, const EvalSubjects& subjects,
                                  const EvalOptions& options, const ProgressFn& progress) {
  if (auto st = check_inputs(clips, subjects, options.holdout); !st) return st.error();
  const std::vector<Fold> folds = make_folds(clips, options.holdout);
  const bool need_tips = std::any_of(subjects.begin(), subjects.end(), [](const auto& s) { return !s.second.model; });
  Totals totals;
  double tags_sum = 0.0;
  for (std::size_t k = 0; k < folds.size(); ++k) {
    std::size_t tags = 0;
    auto models = fold_models(clips, folds[k], options, &tags, need_tips);
    if (!models) return models.error();
    tags_sum += static_cast<double>(tags);
    for (std::size_t c : folds[k].held_out) run_clip(clips[c], subjects.find(clips[c].subject)->second, *models, options, totals);
    if (progress) progress(k + 1, folds.size());
  }
  EvalReport r;
  r.holdout = options.holdout;
  r.clips = clips.size();
  std::set<std::string> ids;
  for (const EvalClip& c : clips) ids.insert(c.subject);
  r.subjects = ids.size();
  r.folds = folds.size();
  r.frames = totals.table[0][kZoneCount].frames;
  r.unscored_frames = totals.unscored;
  r.training_tags_mean = tags_sum / static_cast<double>(folds.size());
  r.wrist_fit_rms_max_m = totals.fit_rms_max;
  for (int m = 0; m < kMethodCount; ++m) {
    const bool has_choice = matcher::has_choice(static_cast<Method>(m));
    r.methods[m].method = static_cast<Method>(m);
    r.methods[m].all = totals.table[m][kZoneCount].mean(has_choice);
    for (int z = 0; z < kZoneCount; ++z) r.methods[m].zones[z] = totals.table[m][z].mean(has_choice);
    for (int p = 0; p < kPathCount; ++p) r.methods[m].paths[p] = totals.paths[m][p].mean(has_choice);
    for (int b = 0; b < kBandCallCount; ++b) r.methods[m].band_calls[b] = totals.band_calls[m][b].mean(has_choice);
  }
  for (const auto& [name, sums] : totals.objects) {
    ObjectReport o{name, sums.clips, {}};
    for (int m = 0; m < kMethodCount; ++m) o.methods[m] = sums.methods[m].mean(has_choice(static_cast<Method>(m)));
    r.objects.push_back(std::move(o));
  }
  return r;
}

}  // namespace graspd::matcher
