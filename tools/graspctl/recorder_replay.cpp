// `graspctl clip replay FILE`: a clip's raw bytes back through the codecs and the Fuser, compared with the stored
// frames (recorder/clip_replay.hpp); `--capture-out DIR` writes each device's stream as a capture file; `--serve`
// plays the devices on ptys for the real drivers (recorder_replay_serve.cpp).
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>

#include <CLI/CLI.hpp>

#include "recorder/clip_replay.hpp"
#include "recorder/clip_replay_capture.hpp"
#include "recorder/file_sink.hpp"
#include "tools/graspctl/commands.hpp"
#include "tools/graspctl/recorder_commands.hpp"
#include "tools/graspctl/recorder_replay_print.hpp"
#include "tools/graspctl/recorder_replay_serve.hpp"

namespace graspd::tools {
namespace {

namespace rec = graspd::recorder;

struct ReplayArgs {
  std::string file;
  bool json = false;
  std::string capture_out;
  std::optional<double> max_delay_ms;  // none: the clip's own (ClipHeader.fuse_delay_ns)
  double max_extrapolation_ms = 20.0;
  double tolerance_t_ms = 4.0;
  double tolerance_mm = 5.0;
  bool cold_clocks = false;
  bool serve = false;
  clip_replay::ServeArgs serve_args;
};

int write_captures(const rec::ClipContents& clip, const std::string& dir, const std::string& stem) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    std::cerr << "graspctl clip replay: --capture-out " << dir << ": " << ec.message() << "\n";
    return 1;
  }
  const core::Nanos origin = rec::earliest_raw_ns(clip);
  for (const v1::ClipDevice device : {v1::CLIP_DEVICE_CYBERGLOVE, v1::CLIP_DEVICE_GYPSY}) {
    const auto cap = rec::device_capture(clip, device, origin);
    if (!cap) continue;
    const std::string path = dir + "/" + stem + "." + std::string(rec::device_name(device)) + "." + cap->extension;
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << cap->text;
    out.close();
    if (!out) {
      std::cerr << "graspctl clip replay: --capture-out: " << path << ": write failed\n";
      return 1;
    }
    std::cerr << "clip replay: wrote " << path << " (" << cap->chunks << " chunks)\n";
  }
  return 0;
}

std::string stem_of(const std::string& file) {
  std::string name = std::filesystem::path(file).filename().string();
  for (const char* ext : {".clip.partial", ".clip"}) {
    const std::string e(ext);
    if (name.size() > e.size() && name.compare(name.size() - e.size(), e.size(), e) == 0) {
      return name.substr(0, name.size() - e.size());
    }
  }
  return name;
}

int run_replay(const ReplayArgs& a) {
  auto data = rec::read_whole_file(a.file);
  if (!data) {
    std::cerr << "graspctl clip replay: " << data.error().message << "\n";
    return 2;
  }
  if (a.serve) {
    const rec::ClipContents clip = rec::walk_clip(*data);
    if (!clip.not_a_clip.empty() || !clip.header) {
      std::cerr << "graspctl clip replay: " << a.file << ": not a readable clip\n";
      return 2;
    }
    return clip_replay::serve_clip(a.serve_args, clip);
  }
  rec::ReplayOptions o;
  if (a.max_delay_ms) o.max_delay_ns = static_cast<core::Nanos>(*a.max_delay_ms * 1e6);
  o.max_extrapolation_ns = static_cast<core::Nanos>(a.max_extrapolation_ms * 1e6);
  o.tolerance.t_ns = static_cast<core::Nanos>(a.tolerance_t_ms * 1e6);
  o.tolerance.position_m = a.tolerance_mm / 1000.0;
  o.warm_clocks = !a.cold_clocks;
  const auto t0 = std::chrono::steady_clock::now();
  auto r = rec::replay_clip(*data, o);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!r) {
    std::cerr << "graspctl clip replay: " << a.file << ": " << r.error().message << "\n";
    return 2;
  }
  if (!a.capture_out.empty()) {
    if (const int rc = write_captures(r->contents, a.capture_out, stem_of(a.file)); rc != 0) return rc;
  }
  std::cout << (a.json ? clip_replay::report_json(*r, o.tolerance, seconds) + "\n"
                       : clip_replay::report_text(*r, o.tolerance, seconds));
  // A bad chunk's frames and raw bytes cannot be compared: a damaged clip does not pass, whatever matched.
  return r->comparison.match && r->contents.skipped.empty() ? 0 : 1;
}

}  // namespace

void add_clip_replay(CLI::App& clip) {
  auto a = std::make_shared<ReplayArgs>();
  auto* cmd = clip.add_subcommand(
      "replay",
      "Feed a clip's raw device bytes back through the real codecs (the CyberGlove record format and the Gypsy "
      "framing from the clip header) and a Fuser built from the header's calibration, and compare the re-fused "
      "frames with the stored ones. Exit 0 when they match within the tolerance, 1 when not (or when a device's "
      "raw chunks are missing, or a chunk is bad: each is named and the walk reads on after it), 2 when the file is not a readable clip. With --serve, play the recorded devices "
      "on ptys for the real drivers instead.");
  cmd->add_option("FILE", a->file, "The clip (.clip or .clip.partial)")->required()->check(CLI::ExistingFile);
  cmd->add_flag("--json", a->json,
                "One JSON object instead of text (with --serve: the pty paths as one JSON line). Its \"re_fused\" is "
                "true when both devices had samples and the frames were fused again (the count is "
                "compare.replayed); \"refused\" is the same value under its old name, deprecated, to be removed");
  cmd->add_option("--capture-out", a->capture_out,
                  "Also write each device's raw stream to DIR/<clip>.<device>.cap (graspd capture, options header) "
                  "or .candump (CAN frames); the start-up exchange a take carries opens each capture")
      ->type_name("DIR");
  cmd->add_option("--max-delay-ms", a->max_delay_ms,
                  "Fuser: host time a glove record waits for the arm (default: the wait the clip was recorded with)");
  cmd->add_option("--max-extrapolation-ms", a->max_extrapolation_ms, "Fuser: farthest arm extrapolation")
      ->capture_default_str();
  cmd->add_option("--tolerance-t-ms", a->tolerance_t_ms,
                  "Largest frame-time difference that still matches (a frame's time is the recorder's device-clock "
                  "fit, which the replay rebuilds from the take's own arrivals; frames out in time alone are "
                  "reported as such)")
      ->capture_default_str();
  cmd->add_flag("--cold-clocks", a->cold_clocks,
                "Start the device-clock fits at the take's first samples instead of as warm as the recorder's were "
                "(prior observations on the line of the take's own arrivals)");
  cmd->add_option("--tolerance-mm", a->tolerance_mm, "Largest keypoint position difference that still matches (hand_rad and cf must agree to 1e-9: they depend on the bytes alone)")
      ->capture_default_str();
  cmd->add_flag("--serve", a->serve,
                "Open one pty per recorded device, print `glove PATH` and `exo PATH` (flushed; --json: one line "
                "{\"glove\":...,\"exo\":...}) and play the recorded device bytes with their original spacing. The "
                "glove's start-up commands are answered from the start-up exchange the take carries (or, in older "
                "clips, from host->device chunks the take holds), else as the CyberGlove emulator does; playback "
                "starts once the glove streams. Ends (hanging up) after the "
                "recording, or at SIGINT/SIGTERM");
  cmd->add_flag("--loop", a->serve_args.loop, "--serve: play the recording over and over until stopped");
  cmd->add_option("--speed", a->serve_args.speed, "--serve: playback speed (2 = twice as fast)")
      ->capture_default_str()->check(CLI::Range(0.01, 100.0));
  cmd->callback([a] {
    a->serve_args.file = a->file;
    a->serve_args.json = a->json;
    if (const int rc = run_replay(*a); rc != 0) throw CLI::RuntimeError(rc);
  });
}

}  // namespace graspd::tools
