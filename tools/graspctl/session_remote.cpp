// `graspctl session ... --socket PATH | --tcp HOST:PORT --token T`: the session requests of graspd.v1 sent to a
// running graspd (the daemon runs the session; this prints its SessionStatus reply).
#include <google/protobuf/util/json_util.h>

#include <filesystem>
#include <iostream>
#include <optional>

#include <fmt/format.h>

#include "daemon/client.hpp"
#include "tools/graspctl/session_cli.hpp"

namespace graspd::tools::session_cli {
namespace {

namespace v1 = graspd::v1;

std::string address_of(const Remote& r) { return r.tcp.empty() ? "unix:" + r.socket : "tcp:" + r.tcp; }

// Connects (authenticating when a token is given), sends one request and returns its Reply; prints the error.
std::optional<v1::Reply> request(const std::string& what, const Remote& r, const v1::ClientMessage& m) {
  const std::string address = address_of(r);
  auto client = daemon::Client::connect(address);
  if (!client) {
    std::cerr << "graspctl session " << what << ": connect " << address << ": " << client.error().message << "\n";
    return std::nullopt;
  }
  if (!r.token.empty()) {
    v1::ClientMessage auth;
    auth.mutable_authenticate()->set_token(r.token);
    auto a = client->request(auth);
    if (!a || (a->has_reply() && a->reply().has_error())) {
      std::cerr << "graspctl session " << what << ": authenticate on " << address << ": "
                << (a ? a->reply().error().message() : a.error().message) << "\n";
      return std::nullopt;
    }
  }
  auto reply = client->request(m);
  if (!reply) {
    std::cerr << "graspctl session " << what << ": " << address << ": " << reply.error().message << "\n";
    return std::nullopt;
  }
  if (!reply->has_reply()) {
    std::cerr << "graspctl session " << what << ": " << address << " sent no Reply\n";
    return std::nullopt;
  }
  if (reply->reply().has_error()) {
    std::cerr << "graspctl session " << what << ": graspd refused: " << reply->reply().error().message() << "\n";
    return std::nullopt;
  }
  return reply->reply();
}

void print_status(const v1::SessionStatus& s, bool json) {
  if (json) {
    std::string out;
    google::protobuf::util::JsonPrintOptions o;
    o.preserve_proto_field_names = true;
    o.always_print_primitive_fields = true;
    (void)google::protobuf::util::MessageToJsonString(s, &out, o);
    std::cout << out << "\n";
    return;
  }
  if (s.session_id().empty()) {
    std::cout << "no session\n";
    return;
  }
  std::cout << fmt::format("session {}  subject {}  object {}{}  {}  {}/{} complete\n", s.session_id(), s.subject(),
                           s.object(), s.object_margin_m() > 0 ? fmt::format(" (margin {} m)", s.object_margin_m()) : "",
                           s.active()                                                  ? "active"
                           : s.last_message().rfind("interrupted session waiting", 0) == 0 ? "interrupted"
                                                                                           : "not active",
                           s.clips_done(), s.clips_total());
  if (!s.trial_id().empty()) {
    std::cout << fmt::format("{} {}: angle {}°, attempt {}\n", s.trial_running() ? "recording" : "next",
                             s.trial_id(), s.angle_deg(), s.attempt());
  }
  if (!s.last_trial_id().empty()) std::cout << "last: " << s.last_trial_id() << " " << s.last_trial_status() << "\n";
  if (!s.last_message().empty()) std::cout << s.last_message() << "\n";
}

void set_vec3(const std::vector<double>& v, v1::Vec3* out) {
  out->set_x(v[0]);
  out->set_y(v[1]);
  out->set_z(v[2]);
}

}  // namespace

int run_remote(RemoteCommand command, const Remote& remote, bool json, const std::string& text) {
  v1::ClientMessage m;
  const char* what = "status";
  switch (command) {
    case RemoteCommand::next: m.mutable_session_next(); what = "next"; break;
    case RemoteCommand::redo: m.mutable_redo_trial(); what = "redo"; break;
    case RemoteCommand::abort: m.mutable_abort_session(); what = "abort"; break;
    case RemoteCommand::status: m.mutable_session_status(); break;
    case RemoteCommand::start_trial: m.mutable_start_trial(); what = "trial start"; break;
    case RemoteCommand::stop_trial: m.mutable_stop_trial(); what = "trial stop"; break;
    case RemoteCommand::note: m.mutable_session_note()->set_text(text); what = "note"; break;
  }
  auto reply = request(what, remote, m);
  if (!reply) return 1;
  print_status(reply->session(), json);
  return 0;
}

v1::SessionStart start_request(const StartArgs& a) {
  v1::SessionStart s;
  std::error_code ec;
  const auto subject = std::filesystem::absolute(a.subject, ec);
  s.set_subject(ec ? a.subject : subject.string());
  s.set_object(a.object);
  for (int angle : a.angles) s.add_angles_deg(angle);
  s.set_attempts(a.attempts);
  set_vec3(a.center, s.mutable_object_center());
  set_vec3(a.size, s.mutable_object_size());
  s.set_object_margin_m(a.object_margin_m);
  s.set_shuffle(a.shuffle);
  s.set_seed(a.seed);
  s.set_session_id(a.session_id);
  s.set_auto_trigger(a.auto_trigger);
  s.set_onset_speed_mps(a.onset_speed);
  s.set_offset_speed_mps(a.offset_speed);
  return s;
}

int run_remote_start(const StartArgs& a) {
  v1::ClientMessage m;
  *m.mutable_session_start() = start_request(a);
  auto reply = request("start --daemon", a.remote, m);
  if (!reply) return 1;
  print_status(reply->session(), false);
  return 0;
}

int run_remote_resume(const ResumeArgs& a) {
  v1::ClientMessage m;
  m.mutable_session_resume()->set_session_id(a.dir);
  auto reply = request("resume --daemon", a.remote, m);
  if (!reply) return 1;
  print_status(reply->session(), false);
  return 0;
}

}  // namespace graspd::tools::session_cli
