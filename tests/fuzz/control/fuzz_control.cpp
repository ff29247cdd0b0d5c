// libFuzzer target for graspd's request handling: the checks every request passes (capture/request_limits.hpp),
// then, for a request they accept, graspd's control handler as the server runs it (the recording session in front
// of the pipeline, no devices), then the reply and the status as the server would send them.
// The input is read structurally: its first bytes choose the request and fill its fields (FuzzedDataProvider); a
// field that names a file gets /dev/zero, /dev/urandom, a FIFO, a directory, a symlink, a missing path, the real
// subject or tree, or a huge or NUL-laden string. With the first byte odd the rest is also tried as a serialised
// ClientMessage as it comes off the wire.
// Invariants (checked with __builtin_trap): a refusal names its field; no request takes more than 2 s (a blocking
// open of the FIFO would hang here, and libFuzzer's -timeout catches that too); every reply and status fits the
// 1 MiB frame cap once fitted.
#include <fuzzer/FuzzedDataProvider.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>

#include "capture/pipeline.hpp"
#include "capture/recording_host.hpp"
#include "capture/request_limits.hpp"
#include "core/subject.hpp"

namespace v1 = graspd::v1;
namespace gd = graspd::capture;

namespace {

void require(bool ok) {
  if (!ok) __builtin_trap();
}

class NullSink final : public gd::EventSink {
 public:
  void publish(const v1::Prediction&) override {}
  void publish(const v1::FusedFrame&) override {}
  void publish(const v1::DeviceStatus&) override {}
  void publish(const v1::SessionEvent&) override {}
};

struct World {
  std::string dir, fifo, subdir, symlink, missing, subject, tree;
  NullSink sink;
  std::unique_ptr<gd::Pipeline> pipeline;
  std::unique_ptr<gd::RecordingHost> host;
};

World& world() {
  static World* w = [] {
    spdlog::set_level(spdlog::level::off);
    auto* x = new World;
    char d[] = "/tmp/graspd-fuzz-control-XXXXXX";
    require(mkdtemp(d) != nullptr);
    x->dir = d;
    std::atexit([] { std::filesystem::remove_all(world().dir); });  // the FIFO, the links and the clips made
    x->fifo = x->dir + "/fifo";
    require(mkfifo(x->fifo.c_str(), 0600) == 0);
    x->subdir = x->dir + "/dir";
    std::filesystem::create_directory(x->subdir);
    x->subject = GRASPD_SOURCE_DIR "/tests/fixtures/subjects/S01.toml";
    x->symlink = x->dir + "/link.toml";
    std::filesystem::create_symlink(x->subject, x->symlink);
    x->missing = x->dir + "/missing.gmt";
    auto subject = graspd::core::load_subject(x->subject);
    require(subject.ok());
    auto p = gd::Pipeline::create(x->sink, *subject);
    require(p.ok());
    x->pipeline = std::move(*p);
    gd::RecordingHostOptions o;
    o.clips_dir = x->dir + "/clips";
    o.subject = *subject;
    o.subject_path = x->subject;
    x->host = std::make_unique<gd::RecordingHost>(x->sink, *x->pipeline, o);
    return x;
  }();
  return *w;
}

std::string pick_string(FuzzedDataProvider& in, bool names_a_file) {
  World& w = world();
  switch (in.ConsumeIntegralInRange<int>(0, names_a_file ? 13 : 5)) {
    case 0: return in.ConsumeRandomLengthString(256);
    case 1: return std::string(in.ConsumeIntegralInRange<std::size_t>(0, 1100000), 'x');  // huge
    case 2: {
      std::string s = in.ConsumeRandomLengthString(64);
      s.insert(s.size() / 2, 1, '\0');
      return s + "/../../etc/shadow";
    }
    case 3: return "bad\nname";
    case 4: return "";
    case 5: return "plain-name";
    case 6: return "/dev/zero";
    case 7: return "/dev/urandom";
    case 8: return w.fifo;
    case 9: return w.subdir;
    case 10: return w.symlink;
    case 11: return w.missing;
    case 12: return w.subject;
    default: return w.subject + std::string(1, '\0') + "/../../etc/shadow";
  }
}

void fill_vec(FuzzedDataProvider& in, v1::Vec3* v) {
  v->set_x(in.ConsumeFloatingPoint<double>());
  v->set_y(in.ConsumeFloatingPoint<double>());
  v->set_z(in.ConsumeFloatingPoint<double>());
}

v1::ClientMessage build(FuzzedDataProvider& in) {
  v1::ClientMessage m;
  m.set_request_id(in.ConsumeIntegral<std::uint64_t>());
  switch (in.ConsumeIntegralInRange<int>(0, 13)) {
    case 0: {
      auto* s = m.mutable_subscribe();
      const int n = in.ConsumeIntegralInRange<int>(0, 40);
      for (int i = 0; i < n; ++i) s->add_streams(static_cast<v1::Stream>(in.ConsumeIntegralInRange<int>(0, 6)));
      break;
    }
    case 1: m.mutable_authenticate()->set_token(pick_string(in, false)); break;
    case 2: m.mutable_get_status(); break;
    case 3: {
      auto* s = m.mutable_set_object();
      s->set_name(pick_string(in, false));
      if (in.ConsumeBool()) fill_vec(in, s->mutable_center());
      if (in.ConsumeBool()) fill_vec(in, s->mutable_size());
      s->set_margin_m(in.ConsumeFloatingPoint<double>());
      break;
    }
    case 4: m.mutable_load_tree()->set_path(pick_string(in, true)); break;
    case 5: {
      auto* s = m.mutable_session_start();
      s->set_subject(in.ConsumeBool() ? "" : pick_string(in, true));
      s->set_object(pick_string(in, false));
      s->set_session_id(in.ConsumeBool() ? "" : pick_string(in, false));
      const int angles = in.ConsumeIntegralInRange<int>(0, 80);
      for (int i = 0; i < angles; ++i) s->add_angles_deg(in.ConsumeIntegralInRange<int>(-400, 400));
      s->set_attempts(in.ConsumeIntegralInRange<std::uint32_t>(0, 2000));
      fill_vec(in, s->mutable_object_center());
      fill_vec(in, s->mutable_object_size());
      s->set_object_margin_m(in.ConsumeFloatingPoint<double>());
      s->set_shuffle(in.ConsumeBool());
      s->set_seed(in.ConsumeIntegral<std::uint64_t>());
      break;
    }
    case 6: m.mutable_session_next(); break;
    case 7: m.mutable_start_trial(); break;
    case 8: m.mutable_stop_trial(); break;
    case 9: m.mutable_redo_trial(); break;
    case 10: m.mutable_abort_session(); break;
    case 11: m.mutable_session_status(); break;
    case 12: m.mutable_session_resume()->set_session_id(pick_string(in, false)); break;
    default: m.mutable_session_note()->set_text(pick_string(in, false)); break;
  }
  return m;
}

void check_fits(v1::ServerMessage& out) {
  require(gd::fit_to_frame_cap(out, 1u << 20));
  require(out.ByteSizeLong() < (1u << 20));
}

void serve(const v1::ClientMessage& m) {
  World& w = world();
  if (auto problem = gd::request_problem(m)) {
    const auto* field = v1::ClientMessage::descriptor()->FindFieldByNumber(m.body_case());
    require(field != nullptr && problem->rfind(field->name() + ".", 0) == 0);
    return;
  }
  using C = v1::ClientMessage;
  if (m.body_case() == C::kSubscribe || m.body_case() == C::kAuthenticate || m.body_case() == C::BODY_NOT_SET) return;
  v1::ServerMessage out;
  const auto t0 = std::chrono::steady_clock::now();
  if (m.has_get_status()) {
    w.host->fill_status(*out.mutable_reply()->mutable_status());
  } else {
    w.host->handle(m, *out.mutable_reply());
  }
  require(std::chrono::steady_clock::now() - t0 < std::chrono::seconds(2));
  check_fits(out);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider in(data, size);
  const bool raw_too = size > 0 && (data[0] & 1) != 0;
  serve(build(in));
  if (raw_too) {
    const std::vector<std::uint8_t> rest = in.ConsumeRemainingBytes<std::uint8_t>();
    v1::ClientMessage wire;
    if (wire.ParseFromArray(rest.data(), static_cast<int>(rest.size()))) serve(wire);
  }
  // A started session is aborted now and then, so that the next inputs meet both states.
  static unsigned n = 0;
  if (++n % 16 == 0) {
    v1::ClientMessage abort;
    abort.mutable_abort_session();
    v1::Reply r;
    world().host->handle(abort, r);
  }
  return 0;
}
