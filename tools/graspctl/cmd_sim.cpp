// graspctl's simulated-subject commands: `emulate subject` (both emulators on ptys, driven by a reaching and
// grasping subject) and `sim dataset` (bundled sessions: subject files, clips of fused frames, tag lines).
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/kinematics.hpp"
#include "core/subject.hpp"
#include "core/version.hpp"
#include "drivers/sim/offline.hpp"
#include "drivers/sim/pose_input.hpp"
#include "drivers/sim/rig.hpp"
#include "drivers/sim/subject_gen.hpp"
#include "fusion/fuser.hpp"
#include "recorder/clip_replay.hpp"
#include "recorder/clip_writer.hpp"
#include "recorder/file_sink.hpp"
#include "recorder/session.hpp"
#include "recorder/session_manifest.hpp"
#include "tools/graspctl/commands.hpp"

namespace graspd::tools {
namespace {

namespace sim = drivers::sim;
using core::Nanos;

std::atomic<bool> g_sim_stop{false};

void install_sim_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = [](int) { g_sim_stop.store(true); };
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

[[noreturn]] void fail(const std::string& message, int code = 1) {
  std::cerr << "graspctl: " << message << "\n";
  throw CLI::RuntimeError(code);
}

sim::RigOptions rig_options(double drift_ppm, double jitter_ms, std::uint64_t seed) {
  sim::RigOptions o;
  o.glove_clock.drift_ppm = -drift_ppm;
  o.exo_clock.drift_ppm = drift_ppm;
  o.jitter_ns = static_cast<Nanos>(jitter_ms * 1e6);
  o.seed = seed;
  return o;
}

// ---- emulate subject ---------------------------------------------------------------------------------------

struct EmulateArgs {
  std::string subject;
  std::vector<double> center, size;
  std::vector<int> angles;
  int attempts = 1;
  std::uint64_t seed = 1;
  bool loop = false;
  double drift_ppm = 200.0;
  double jitter_ms = 2.0;
  int priority = 0;
  bool poses = false;
  bool list_trials = false;
};

std::vector<double> vec3(const core::Vec3& v) { return {v.x, v.y, v.z}; }

// The protocol's trials, every one with the same object (a recorded session names one object): the subject's
// default object (sim::object_for) unless --object-center / --object-size say otherwise.
std::vector<sim::TrialSpec> emulated_trials(const EmulateArgs& a, const core::Subject& subject) {
  sim::GraspObject object = sim::object_for(subject);
  if (!a.center.empty()) object.center_m = {a.center[0], a.center[1], a.center[2]};
  if (!a.size.empty()) object.size_m = {a.size[0], a.size[1], a.size[2]};
  object.margin_m = sim::default_grasp_margin_m(object.size_m);
  std::vector<sim::TrialSpec> specs;
  for (const sim::TrialSpec& s : sim::protocol_trials(object, a.attempts, a.seed)) {
    if (a.angles.empty() || std::find(a.angles.begin(), a.angles.end(), s.angle_deg) != a.angles.end()) {
      specs.push_back(s);
    }
  }
  if (specs.empty()) fail("emulate subject: --angle: only 0, 30, 60 and 90 are protocol angles", 2);
  return specs;
}

// --list-trials: one JSON line a trial, what one pass plays.
void print_trials(const std::vector<sim::TrialSpec>& specs, const sim::TrialSequence& seq) {
  for (std::size_t i = 0; i < specs.size(); ++i) {
    const nlohmann::json j = {{"trial", i}, {"angle_deg", specs[i].angle_deg}, {"attempt", specs[i].attempt + 1},
                              {"object_center_m", vec3(specs[i].object.center_m)},
                              {"object_size_m", vec3(specs[i].object.size_m)},
                              {"object_margin_m", specs[i].object.margin_m},
                              {"start_s", static_cast<double>(seq.trial_start_ns(i)) / 1e9},
                              {"duration_s", static_cast<double>(seq.trial_start_ns(i + 1) - seq.trial_start_ns(i)) / 1e9}};
    std::cout << j.dump() << "\n";
  }
}

int run_emulate_subject(const EmulateArgs& a) {
  auto subject = core::load_subject(a.subject);
  if (!subject) fail("emulate subject: " + subject.error().message, 2);
  const std::vector<sim::TrialSpec> specs = emulated_trials(a, *subject);
  auto seq = sim::TrialSequence::create(*subject, sim::SubjectStyle{}, specs, a.loop);
  if (!seq) fail("emulate subject: " + a.subject + ": " + seq.error().message, 2);
  if (a.list_trials) {
    print_trials(specs, *seq);
    return 0;
  }
  const core::Vec3 c = specs.front().object.center_m, z = specs.front().object.size_m;
  std::cerr << "emulate subject: " << subject->id << " grasps one object in every trial: a " << z.x << " x " << z.y
            << " x " << z.z << " m box centred at " << c.x << "," << c.y << "," << c.z << " m, grasp margin "
            << specs.front().object.margin_m << " m\n";
  sim::RigOptions options = rig_options(a.drift_ppm, a.jitter_ms, a.seed);
  options.realtime_priority = a.priority;
  if (a.poses) options.initial_pose = sim::HeldPose::null_pose;
  auto rig = sim::SimRig::open(std::move(*seq), options);
  if (!rig) fail("emulate subject: " + rig.error().message);
  install_sim_stop_handlers();  // before the paths go out: whoever reads them may stop us at once
  std::cout << "glove " << (*rig)->glove_path() << "\n" << "exo " << (*rig)->exo_path() << std::endl;
  std::unique_ptr<sim::PoseInputThread> input;
  if (a.poses) {
    sim::SimRig* r = rig->get();
    input = std::make_unique<sim::PoseInputThread>(
        STDIN_FILENO, [r](sim::HeldPose p) { r->hold(p); std::cout << "pose " << sim::to_string(p) << std::endl; },
        [](const std::string& e) { std::cerr << "graspctl: emulate subject: --poses: stdin: " << e << std::endl; });
  }
  if (auto st = (*rig)->run(g_sim_stop); !st) fail("emulate subject: " + st.error().message);
  input.reset();
  const sim::RigStats& s = (*rig)->stats();
  std::cerr << "emulate subject: " << s.glove_records << " glove records, " << s.exo_frames << " exoskeleton frames, "
            << s.write_failures << " dropped (nobody reading)\n";
  return 0;
}

void add_emulate_subject(CLI::App& emulate) {
  auto a = std::make_shared<EmulateArgs>();
  auto* cmd = emulate.add_subcommand(
      "subject",
      "A simulated subject reaching for and grasping an object, on two ptys: a CyberGlove (the full command "
      "protocol) and a Gypsy exoskeleton (streaming serial frames), both read from one timeline. Prints "
      "`glove /dev/pts/N` then `exo /dev/pts/M` (one line each, flushed) and streams until SIGINT/SIGTERM: the "
      "trials (0°, 30°, 60°, 90° about the object's Z axis, --attempts each) once and then rest, or over and "
      "over with --loop. Every trial grasps the same object, as a recorded session does (stderr says which). The glove's clock runs −P ppm and the exoskeleton's +P ppm (--drift-ppm P); every "
      "record or frame arrives within ±J ms of its sampling instant (--jitter-ms J). With --poses the subject "
      "instead holds the null pose and then does what stdin says, one word a line: `null` (every arm joint at "
      "0, hand relaxed), `flat` or `fist` (arm at rest, the glove at the subject's flat_raw / fist_raw), `reach` "
      "(the trials, from their start); each is acknowledged on stdout as `pose WORD`.");
  cmd->add_option("--subject", a->subject, "Subject file (TOML): calibration, segment lengths, channel map")
      ->required()->check(CLI::ExistingFile);
  cmd->add_option("--object-center", a->center, "Object centre x,y,z in the lab frame, metres "
                  "(default: 0.40 m in front of the shoulder, 0.25 m below, 0.06 m toward the midline)")
      ->delimiter(',')->expected(3);
  cmd->add_option("--object-size", a->size,
                  "Object box extents dx,dy,dz, metres, for every trial (default: the subject's default object, "
                  "a 0.06,0.06,0.12 box); its grasp margin is the size's: 0.10 m for a handle (dz >= 2.5 × its width), else 0")
      ->delimiter(',')->expected(3);
  cmd->add_option("--angle", a->angles, "Only these approach angles (repeatable; 0, 30, 60, 90)");
  cmd->add_option("--attempts", a->attempts, "Attempts per angle in one pass")->capture_default_str()
      ->check(CLI::Range(1, 100));
  cmd->add_option("--seed", a->seed, "Seed of the trial-to-trial variation and of the jitter")->capture_default_str();
  cmd->add_flag("--loop", a->loop, "Repeat the trials until stopped (default: one pass, then rest)");
  cmd->add_flag("--list-trials", a->list_trials,
                "Print the trials one pass plays, one JSON line each (trial, angle_deg, attempt, object_center_m, "
                "object_size_m, object_margin_m, start_s, duration_s), and exit without opening the ptys");
  cmd->add_flag("--poses", a->poses, "Hold calibration poses read from stdin (null|flat|fist|reach a line); "
                "starts in the null pose");
  cmd->add_option("--drift-ppm", a->drift_ppm, "Device clock drift P: glove −P ppm, exoskeleton +P ppm")
      ->capture_default_str();
  cmd->add_option("--jitter-ms", a->jitter_ms, "Arrival jitter J: uniform in ±J ms around the sampling instant")
      ->capture_default_str()->check(CLI::Range(0.0, 4.0));
  cmd->add_option("--realtime-priority", a->priority,
                  "SCHED_FIFO priority for the emulator thread (0 = normal; keeps timing on a loaded host)")
      ->capture_default_str()->check(CLI::Range(0, 99));
  cmd->callback([a] { run_emulate_subject(*a); });
}

// ---- sim dataset -------------------------------------------------------------------------------------------

struct DatasetArgs {
  int subjects = 2;  // ~8 MB a subject at 100 Hz: 2 keep the bundle under 20 MB
  std::string out;
  std::uint64_t seed = 1;
  int attempts = 10;
  double drift_ppm = 200.0;
  double jitter_ms = 2.0;
  int interval = 10;
};

// The name a dataset gives its object: what it is and its width in millimetres ("handle-25mm", "box-60mm").
std::string object_name(const core::Vec3& size_m) {
  const double width_m = std::min(size_m.x, size_m.y);
  const char* kind = size_m.z >= 2.5 * width_m ? "handle" : "box";
  return std::string(kind) + "-" + std::to_string(static_cast<int>(std::lround(width_m * 1000.0))) + "mm";
}

v1::ClipHeader clip_header(const sim::SimulatedSubject& s, const sim::TrialSpec& spec, const std::string& id,
                           Nanos start_ns, const sim::OfflineStreams& streams) {
  v1::ClipHeader h;
  h.set_format_version(1);
  h.set_subject_id(s.subject.id);
  h.set_subject_toml(core::format_subject(s.subject));
  recorder::fill_clip_calibration(s.subject, *h.mutable_calibration());
  h.set_object_name(object_name(spec.object.size_m));
  for (double v : vec3(spec.object.center_m)) h.add_object_center_m(v);
  for (double v : vec3(spec.object.size_m)) h.add_object_size_m(v);
  h.set_object_margin_m(spec.object.margin_m);
  h.set_angle_deg(spec.angle_deg);
  h.set_attempt(static_cast<std::uint32_t>(spec.attempt + 1));
  auto* glove = h.add_devices();
  glove->set_device(v1::CLIP_DEVICE_CYBERGLOVE);
  glove->set_name("cyberglove");
  glove->set_port("sim");
  glove->set_transport("replay");
  (*glove->mutable_options())["sensors"] = std::to_string(streams.glove_format.sensors);
  (*glove->mutable_options())["timestamp"] = "1";
  (*glove->mutable_options())["status"] = "1";
  auto* exo = h.add_devices();
  exo->set_device(v1::CLIP_DEVICE_GYPSY);
  exo->set_name("gypsy");
  exo->set_port("sim");
  exo->set_transport("replay");
  (*exo->mutable_options())["channels"] = std::to_string(streams.exo_channels);
  h.set_software_version(core::kVersion);
  h.set_start_host_ns(start_ns);
  h.set_session_id(s.subject.id + "-sim");
  h.set_trial_id(id);
  h.set_clip_name(id);
  return h;
}

std::vector<fusion::FusedFrame> fuse_all(const core::Subject& subject, const sim::DecodedSamples& d) {
  fusion::FuserOptions fo;
  fo.max_delay_ns = recorder::kRecordedFuseDelayNs;  // as every front end fuses recorded frames
  auto fuser = fusion::Fuser::create(subject, fo);
  if (!fuser) fail("sim dataset: subject " + subject.id + ": " + fuser.error().message);
  std::vector<fusion::FusedFrame> frames;
  fuser->fuse_recorded(d.glove, d.exo, frames);
  return frames;
}

// One tag line every `interval` frames (docs/tags-and-queries.md "Tag line").
void write_tags(std::ostream& out, const std::string& clip, const std::vector<fusion::FusedFrame>& frames,
                int interval) {
  for (std::size_t i = 0; i < frames.size(); i += static_cast<std::size_t>(interval)) {
    const fusion::FusedFrame& f = frames[i];
    const core::Vec3 next = i + 1 < frames.size() ? frames[i + 1].wrist : f.wrist;
    const core::ArmComponents arm = core::arm_components(f.shoulder, f.elbow, f.wrist, next);
    nlohmann::json j = {{"clip", clip}, {"frame", i}, {"cf", f.cf}};
    j["arm"] = {{"velocity", vec3(arm.velocity)}, {"pole", vec3(arm.pole)}, {"forearm", vec3(arm.forearm)}};
    j["hand"] = std::vector<double>(f.hand_rad.begin(), f.hand_rad.end());
    out << j.dump() << "\n";
  }
}

struct TrialOutput {
  std::vector<const sim::TimedBytes*> glove, exo;
  std::vector<fusion::FusedFrame> frames;
};

void write_clip(recorder::FileSystem& fs, const std::string& dir, const std::string& id,
                const v1::ClipHeader& header, const TrialOutput& t, Nanos start_ns, Nanos end_ns) {
  auto w = recorder::ClipWriter::open(fs, dir, id, header, start_ns);
  if (!w) fail("sim dataset: " + dir + "/" + id + ": " + w.error().message);
  auto check = [&](const core::Status& st) {
    if (!st) fail("sim dataset: " + dir + "/" + id + ": " + st.error().message);
  };
  v1::TrialEvent ev;
  ev.set_kind(v1::TRIAL_EVENT_START);
  ev.set_host_ns(start_ns);
  check((*w)->append_event(ev, start_ns));
  std::size_t gi = 0, ei = 0, fi = 0;
  auto raw = [&](const sim::TimedBytes& b, v1::ClipDevice device) {
    v1::RawChunk r;
    r.set_device(device);
    r.set_direction(v1::RAW_DIRECTION_FROM_DEVICE);
    r.set_host_ns(b.host_ns);
    r.set_data(std::string(b.bytes.begin(), b.bytes.end()));
    check((*w)->append_raw(r, b.host_ns));
  };
  const std::size_t sensors = static_cast<std::size_t>(header.calibration().glove_sensors());
  while (gi < t.glove.size() || ei < t.exo.size() || fi < t.frames.size()) {
    const Nanos tg = gi < t.glove.size() ? t.glove[gi]->host_ns : INT64_MAX;
    const Nanos te = ei < t.exo.size() ? t.exo[ei]->host_ns : INT64_MAX;
    const Nanos tf = fi < t.frames.size() ? t.frames[fi].arrival_ns : INT64_MAX;
    if (tg <= te && tg <= tf) raw(*t.glove[gi++], v1::CLIP_DEVICE_CYBERGLOVE);
    else if (te <= tf) raw(*t.exo[ei++], v1::CLIP_DEVICE_GYPSY);
    else check((*w)->append_frame(recorder::to_clip_frame(t.frames[fi], sensors), t.frames[fi].arrival_ns)), ++fi;
  }
  ev.set_kind(v1::TRIAL_EVENT_STOP);
  ev.set_host_ns(end_ns);
  check((*w)->append_event(ev, end_ns));
  if (auto done = (*w)->finish(v1::CLIP_STATUS_COMPLETE, "", end_ns); !done) {
    fail("sim dataset: " + dir + "/" + id + ": " + done.error().message);
  }
}

// One subject's session with one object (the session's rule): a warm-up trial (not recorded, lets the clock fits
// settle), then 4 angles × attempts. The subjects take the default objects in turn (P01 the handle, P02 the 6 cm
// box, P03 the 9 cm box, P04 the handle, ...).
std::size_t write_subject(const DatasetArgs& a, int index, std::ostream& tags) {
  auto s = sim::make_simulated_subject(index, a.seed);
  if (!s) fail("sim dataset: " + s.error().message);
  const std::vector<core::Vec3> sizes = sim::default_object_sizes();
  s->object.size_m = sizes[static_cast<std::size_t>(index) % sizes.size()];
  s->object.margin_m = sim::default_grasp_margin_m(s->object.size_m);
  const std::string dir = a.out + "/" + s->subject.id;
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/" + s->subject.id + ".toml") << core::format_subject(s->subject);
  std::vector<sim::TrialSpec> specs = sim::protocol_trials(s->object, a.attempts, a.seed * 1000 + index);
  specs.insert(specs.begin(), specs.front());
  auto seq = sim::TrialSequence::create(s->subject, s->style, specs, false);
  if (!seq) fail("sim dataset: " + seq.error().message);
  const Nanos t0 = 1000 * core::kNsPerSec;
  const sim::OfflineStreams streams = sim::make_offline_streams(
      *seq, rig_options(a.drift_ppm, a.jitter_ms, a.seed + index), t0, seq->pass_duration_ns());
  const std::vector<fusion::FusedFrame> frames = fuse_all(s->subject, sim::decode_offline(streams));
  recorder::PosixFileSystem fs;
  recorder::SessionManifest manifest;
  manifest.session_id = s->subject.id + "-sim";
  manifest.subject_id = s->subject.id;
  manifest.object_name = object_name(s->object.size_m);
  manifest.object_margin_m = s->object.margin_m;
  for (std::size_t i = 1; i < specs.size(); ++i) {
    const Nanos start = t0 + seq->trial_start_ns(i), end = t0 + seq->trial_start_ns(i + 1);
    TrialOutput t;
    for (const auto& b : streams.glove) if (b.host_ns >= start && b.host_ns < end) t.glove.push_back(&b);
    for (const auto& b : streams.exo) if (b.host_ns >= start && b.host_ns < end) t.exo.push_back(&b);
    for (const auto& f : frames) if (f.t_ns >= start && f.t_ns < end) t.frames.push_back(f);
    char id[64];
    std::snprintf(id, sizeof id, "%s-a%02d-t%02d", s->subject.id.c_str(), specs[i].angle_deg, specs[i].attempt + 1);
    write_clip(fs, dir, id, clip_header(*s, specs[i], id, start, streams), t, start, end);
    write_tags(tags, id, t.frames, a.interval);
    manifest.upsert({id, std::string(id) + ".clip", static_cast<double>(specs[i].angle_deg),
                     static_cast<std::uint32_t>(specs[i].attempt + 1), "complete", t.frames.size(), end - start, ""});
  }
  if (auto st = recorder::save_manifest(fs, dir, manifest); !st) fail("sim dataset: " + dir + ": " + st.error().message);
  return specs.size() - 1;
}

std::uintmax_t tree_bytes(const std::string& dir) {
  std::uintmax_t n = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) n += e.file_size();
  }
  return n;
}

void run_dataset(const DatasetArgs& a) {
  std::filesystem::create_directories(a.out);
  std::ofstream tags(a.out + "/tags.jsonl");
  if (!tags) fail("sim dataset: " + a.out + "/tags.jsonl: cannot open for writing");
  std::size_t clips = 0;
  for (int i = 0; i < a.subjects; ++i) {
    clips += write_subject(a, i, tags);
    if (stderr_is_terminal()) std::cerr << "\rsim dataset: subject " << (i + 1) << "/" << a.subjects << std::flush;
  }
  if (stderr_is_terminal()) std::cerr << "\n";
  tags.close();
  std::cout << "sim dataset: " << a.subjects << " subjects, " << clips << " clips, " << tree_bytes(a.out)
            << " bytes in " << a.out << "\n";
}

void add_sim_dataset(CLI::App& app) {
  auto* simcmd = app.add_subcommand("sim", "Simulated subjects: bundled data sets");
  simcmd->require_subcommand(1);
  auto a = std::make_shared<DatasetArgs>();
  auto* cmd = simcmd->add_subcommand(
      "dataset",
      "Write simulated sessions: per subject DIR/Pnn/ with Pnn.toml (the subject file), one .clip per trial "
      "(one object a subject, taken in turn: a 2.5 cm handle with a 0.10 m grasp margin, a 6 cm box and a 9 cm box "
      "with none, recorded in the headers and session.json; 4 angles × --attempts; raw "
      "device bytes and fused frames, made by the devices' codecs and fusion from the simulated subject with "
      "drifting clocks and jitter) and session.json; plus DIR/tags.jsonl (tag "
      "interchange lines every --interval frames, for `graspctl tree build --tags`). Deterministic by --seed.");
  cmd->add_option("--subjects", a->subjects, "Number of simulated subjects")->capture_default_str()
      ->check(CLI::Range(1, 50));
  cmd->add_option("--out", a->out, "Output directory (created)")->required();
  cmd->add_option("--seed", a->seed, "Seed of the subjects, their trials and the jitter")->capture_default_str();
  cmd->add_option("--attempts", a->attempts, "Attempts per angle")->capture_default_str()->check(CLI::Range(1, 100));
  cmd->add_option("--drift-ppm", a->drift_ppm, "Device clock drift P: glove −P ppm, exoskeleton +P ppm")
      ->capture_default_str();
  cmd->add_option("--jitter-ms", a->jitter_ms, "Arrival jitter: uniform in ±J ms")->capture_default_str()
      ->check(CLI::Range(0.0, 4.0));
  cmd->add_option("--interval", a->interval, "Frames between tag lines (the matcher's default: 10)")
      ->capture_default_str()->check(CLI::Range(1, 1000));
  cmd->callback([a] { run_dataset(*a); });
}

}  // namespace

void add_sim_commands(CLI::App& app, CLI::App& emulate) {
  add_emulate_subject(emulate);
  add_sim_dataset(app);
}

}  // namespace graspd::tools
