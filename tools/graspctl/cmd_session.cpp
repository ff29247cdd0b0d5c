// `graspctl session start|resume|status|next|redo|abort|note|trial`: guided recording sessions, in-process
// (devices read here) or in graspd (--daemon, --socket, --tcp). The commands run in session_*.cpp.
#include <memory>

#include "tools/graspctl/commands.hpp"
#include "tools/graspctl/recorder_commands.hpp"
#include "tools/graspctl/session_cli.hpp"

namespace graspd::tools {
namespace {

using namespace session_cli;

void add_remote_options(CLI::App* cmd, Remote& r) {
  cmd->add_option("--socket", r.socket, "graspd's Unix socket")->capture_default_str();
  cmd->add_option("--tcp", r.tcp, "Talk to graspd over TCP instead: HOST:PORT (e.g. 127.0.0.1:7390)");
  cmd->add_option("--token", r.token, "The server's token (control requests over TCP need it)");
}

void add_device_options(CLI::App* cmd, Devices& d) {
  cmd->add_option("--glove", d.glove, "CyberGlove port (a tty or pty path), read in-process");
  cmd->add_option("--exo", d.exo, "Gypsy exoskeleton port (a tty or pty path), read in-process");
  cmd->add_option("--wait-devices", d.wait_devices_s,
                  "Seconds to wait for both devices to stream before taking commands")
      ->capture_default_str()->check(CLI::Range(0.0, 600.0));
}

constexpr const char* kLiveHelp =
    " On a terminal: a prompt with the trial, angle and attempt n/N, a progress bar for the whole session and a "
    "device-health line per device (~4 Hz); keys: space/enter start or stop the trial (stop moves on to the next "
    "trial, ready to start), n skip the current trial (it stays pending and comes round again at the end; with a "
    "trial running, n stops it and moves on as stop does), r redo the last trial, t add a note, a abort, q quit "
    "(the session stays resumable). When stdin is not a terminal: one command per line (start, stop, next = n, "
    "redo, note TEXT, abort, quit, wait SECONDS, status) and one JSON line "
    "per event on stdout ({\"session_event\":…}, {\"device_status\":…} on a state change, {\"error\":…}); the end "
    "of input quits as q does. SIGINT/SIGTERM quit likewise.";

void add_start(CLI::App& session) {
  auto a = std::make_shared<StartArgs>();
  auto* cmd = session.add_subcommand(
      "start",
      std::string("Start a guided session: one clip per trial (angles × attempts, in order or shuffled with a "
                  "recorded seed) written to --out with session.json kept current. Trials start and stop on the "
                  "operator's command, or on motion onset / offset with --auto (wrist speed above --onset-speed "
                  "for 50 ms / below --offset-speed for 300 ms; each clip keeps 0.5 s before the onset). A device "
                  "lost mid-trial makes the trial incomplete (the gap is recorded); a full disk fails it; earlier "
                  "clips stay intact.") + kLiveHelp);
  cmd->add_option("--subject", a->subject, "Subject file (TOML): id and calibration for the clip headers")
      ->required()->check(CLI::ExistingFile);
  cmd->add_option("--object", a->object, "Object name")->required();
  cmd->add_option("--center", a->center, "Object centre X,Y,Z, lab frame, metres")->required()
      ->delimiter(',')->expected(3);
  cmd->add_option("--size", a->size, "Object box edges DX,DY,DZ, metres")->required()->delimiter(',')->expected(3);
  cmd->add_option("--object-margin", a->object_margin_m, "The object's grasp margin, metres: recorded in session.json "
                  "and every clip header; the matcher's zones use the box grown by it on every side")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  cmd->add_option("--out", a->out, "Session directory (created; must not hold a session already)");
  cmd->add_option("--session-id", a->session_id, "Session id (default SUBJECT-OBJECT-<UTC date and time>, e.g. S01-mug-20261213T044500Z)");
  cmd->add_option("--angles", a->angles, "Approach angles about the object's Z axis, degrees (default 0,30,60,90)")
      ->delimiter(',');
  cmd->add_option("--attempts", a->attempts, "Attempts per angle")->capture_default_str()->check(CLI::Range(1, 999));
  cmd->add_flag("--shuffle", a->shuffle, "Record the trials in an order shuffled from --seed (kept in session.json)");
  cmd->add_option("--seed", a->seed, "Seed of the shuffled order")->capture_default_str();
  cmd->add_flag("--auto", a->auto_trigger, "Start and stop trials on motion onset and offset");
  cmd->add_option("--onset-speed", a->onset_speed, "Onset wrist speed, m/s (with --auto)")->capture_default_str();
  cmd->add_option("--offset-speed", a->offset_speed, "Offset wrist speed, m/s (with --auto)")->capture_default_str();
  add_device_options(cmd, a->devices);
  cmd->add_flag("--daemon", a->daemon, "Start the session in graspd (its devices and clip directory) instead");
  add_remote_options(cmd, a->remote);
  cmd->callback([a] {
    if (!a->daemon && a->out.empty()) throw CLI::ValidationError("--out", "required unless --daemon");
    if (const int rc = run_start(*a); rc != 0) throw CLI::RuntimeError(rc);
  });
}

void add_resume(CLI::App& session) {
  auto a = std::make_shared<ResumeArgs>();
  auto* cmd = session.add_subcommand(
      "resume",
      std::string("Continue an interrupted or quit session where it stopped: a trial left mid-recording "
                  "(.clip.partial, manifest \"recording\") is recovered into an incomplete clip, kept, and recorded "
                  "again; finished trials are not redone.") + kLiveHelp);
  cmd->add_option("DIR", a->dir, "The session directory (with --daemon: the session id; empty = the last one)");
  add_device_options(cmd, a->devices);
  cmd->add_flag("--daemon", a->daemon, "Resume the session in graspd instead");
  add_remote_options(cmd, a->remote);
  cmd->callback([a] {
    if (!a->daemon && a->dir.empty()) throw CLI::ValidationError("DIR", "required unless --daemon");
    if (const int rc = run_resume(*a); rc != 0) throw CLI::RuntimeError(rc);
  });
}

void add_status(CLI::App& session) {
  auto a = std::make_shared<StatusArgs>();
  auto* cmd = session.add_subcommand(
      "status", "A session's progress: from DIR's session.json offline (counts, the next trial, every recorded "
                "trial with its clip and why it is incomplete or failed), or without DIR graspd's session status");
  cmd->add_option("DIR", a->dir, "Session directory (read offline)");
  cmd->add_flag("--json", a->json, "One JSON object instead of text");
  add_remote_options(cmd, a->remote);
  cmd->callback([a] {
    const int rc = a->dir.empty() ? run_remote(RemoteCommand::status, a->remote, a->json) : run_status_offline(*a);
    if (rc != 0) throw CLI::RuntimeError(rc);
  });
}

void add_remote(CLI::App& parent, const char* name, const char* help, RemoteCommand command) {
  auto r = std::make_shared<Remote>();
  auto json = std::make_shared<bool>(false);
  auto* cmd = parent.add_subcommand(name, help);
  add_remote_options(cmd, *r);
  cmd->add_flag("--json", *json, "Print graspd's SessionStatus reply as JSON");
  cmd->callback([r, json, command] {
    if (const int rc = run_remote(command, *r, *json); rc != 0) throw CLI::RuntimeError(rc);
  });
}

void add_note(CLI::App& session) {
  auto r = std::make_shared<Remote>();
  auto text = std::make_shared<std::string>();
  auto* cmd = session.add_subcommand("note", "Attach a note to graspd's running trial, else to the last recorded one");
  cmd->add_option("TEXT", *text, "The note")->required();
  add_remote_options(cmd, *r);
  cmd->callback([r, text] {
    if (const int rc = run_remote(RemoteCommand::note, *r, false, *text); rc != 0) throw CLI::RuntimeError(rc);
  });
}

}  // namespace

void add_session_commands(CLI::App& app) {
  auto* session = app.add_subcommand(
      "session", "Guided recording sessions: one subject, one object, angles × attempts, one clip per trial");
  session->require_subcommand(1);
  add_start(*session);
  add_resume(*session);
  add_status(*session);
  add_remote(*session, "next",
             "Tell graspd's session to skip the current trial (it stays pending and comes round again at the end; "
             "`trial stop` already moves on). A running trial is stopped instead, as `trial stop` does",
             RemoteCommand::next);
  add_remote(*session, "redo", "Tell graspd's session to record the last trial again (a new clip; the old is kept)",
             RemoteCommand::redo);
  add_remote(*session, "abort", "Abort graspd's session (a running trial is kept, incomplete)", RemoteCommand::abort);
  add_note(*session);
  add_session_export(*session);
  auto* trial = session->add_subcommand("trial", "Start or stop graspd's current trial");
  trial->require_subcommand(1);
  add_remote(*trial, "start", "Start recording graspd's current trial", RemoteCommand::start_trial);
  add_remote(*trial, "stop", "Stop graspd's running trial (its clip is finalised)", RemoteCommand::stop_trial);
}

}  // namespace graspd::tools
