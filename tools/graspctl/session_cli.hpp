// `graspctl session ...`: the arguments of each command and the functions that run them. cmd_session.cpp wires
// them into CLI11; session_live.cpp runs a session in-process (the capture library's pipeline and recording host,
// the operator's prompt); session_remote.cpp sends the same commands to graspd; session_status.cpp prints a manifest offline.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "graspd/v1/graspd.pb.h"

namespace graspd::tools::session_cli {

struct Remote {
  std::string socket = "/run/graspd/graspd.sock";
  std::string tcp;    // HOST:PORT
  std::string token;
};

struct Devices {
  std::string glove;  // CyberGlove port (tty / pty path)
  std::string exo;    // Gypsy port
  double wait_devices_s = 10.0;  // wait this long for both to stream before taking commands
};

struct StartArgs {
  std::string subject;  // subject file
  std::string object;
  std::vector<double> center, size;
  double object_margin_m = 0.0;  // the object's grasp margin
  std::string out;      // session directory
  std::string session_id;
  std::vector<int> angles;   // empty = 0, 30, 60, 90
  std::uint32_t attempts = 10;
  bool shuffle = false;
  std::uint64_t seed = 0;
  bool auto_trigger = false;
  double onset_speed = 0.15;
  double offset_speed = 0.05;
  Devices devices;
  bool daemon = false;  // start it in graspd instead of in-process
  Remote remote;
};

struct ResumeArgs {
  std::string dir;      // in-process: the session directory; --daemon: the session id ("" = the last one)
  Devices devices;
  bool daemon = false;
  Remote remote;
};

struct StatusArgs {
  std::string dir;      // "" = ask graspd
  bool json = false;
  Remote remote;
};

int run_start(const StartArgs& args);    // session_live.cpp (or session_remote.cpp with --daemon)
int run_resume(const ResumeArgs& args);
int run_status_offline(const StatusArgs& args);  // session_status.cpp

// session_remote.cpp: one request to graspd, its SessionStatus printed (JSON with json).
enum class RemoteCommand { next, redo, abort, status, start_trial, stop_trial, note };
int run_remote(RemoteCommand command, const Remote& remote, bool json, const std::string& text = "");
int run_remote_start(const StartArgs& args);
// The SessionStart request of `session start`'s arguments: what graspd is sent, and what the in-process session
// builds its plan from (capture::session_plan), so both check and name a session alike.
graspd::v1::SessionStart start_request(const StartArgs& args);
int run_remote_resume(const ResumeArgs& args);

}  // namespace graspd::tools::session_cli
