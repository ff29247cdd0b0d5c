// Child processes with bounded stops, log polling, the glove cable and the running take's file (see
// session_harness.hpp).
#include "session_harness.hpp"

#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <sched.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <mutex>
#include <span>
#include <sstream>
#include <stdexcept>

#include "recorder/clip_reader.hpp"
#include "tests/support/read_text.hpp"

namespace graspd::e2e {

namespace fs = std::filesystem;
namespace tp = drivers::transport;
namespace v1 = graspd::v1;

Child::Child(const std::vector<std::string>& argv, const fs::path& log) {
  pid_ = ::fork();
  if (pid_ < 0) throw std::runtime_error("fork failed");
  if (pid_ == 0) {
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);  // never outlive a test that crashed
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      ::dup2(fd, STDOUT_FILENO);
      ::dup2(fd, STDERR_FILENO);
    }
    const int null = ::open("/dev/null", O_RDONLY);
    if (null >= 0) ::dup2(null, STDIN_FILENO);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    ::execv(args[0], args.data());
    ::_exit(127);
  }
}

int Child::stop() {
  if (pid_ <= 0) return 0;
  ::kill(pid_, SIGTERM);
  int status = 0;
  for (int i = 0; i < 500; ++i) {
    if (::waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      return status;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ::kill(pid_, SIGKILL);
  ::waitpid(pid_, &status, 0);
  pid_ = -1;
  return -1;
}

Child::~Child() { (void)stop(); }

std::string read_file(const fs::path& path) { return graspd::testing::read_text(path); }

std::string wait_for_line(const fs::path& log, const std::string& prefix, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    std::istringstream in(read_file(log));
    for (std::string line; std::getline(in, line);) {
      if (line.rfind(prefix, 0) == 0) return line.substr(prefix.size());
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return "";
}

bool make_thread_realtime(int priority) {
  sched_param p{};
  p.sched_priority = priority;
  return priority > 0 && ::pthread_setschedparam(::pthread_self(), SCHED_FIFO, &p) == 0;
}

TakeSoFar take_so_far(const fs::path& session_dir) {
  TakeSoFar t;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(session_dir, ec)) {
    if (e.path().extension() != ".partial") continue;
    const std::string text = read_file(e.path());  // a chunk still being written ends the scan early: fine
    const std::span<const std::uint8_t> bytes(reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
    recorder::ScanVisitors v;
    v.on_frame = [&](const v1::ClipFrame&, std::uint64_t) { ++t.frames; };
    v.on_raw = [&](const v1::RawChunk& r, std::uint64_t) {
      if (r.startup() || r.direction() != v1::RAW_DIRECTION_FROM_DEVICE) return;
      ++(r.device_name() == "glove" ? t.glove_raw : t.exo_raw);
    };
    const recorder::ClipScan scan = recorder::scan_clip(bytes, v);
    for (const auto& ev : scan.events) {
      t.lost += ev.kind() == v1::TRIAL_EVENT_DEVICE_LOST ? 1 : 0;
      t.back += ev.kind() == v1::TRIAL_EVENT_DEVICE_BACK ? 1 : 0;
      t.gaps += ev.kind() == v1::TRIAL_EVENT_GAP ? 1 : 0;
    }
    t.found = true;
    break;  // one take runs at a time
  }
  return t;
}

GloveCable::GloveCable(const std::string& emulator_pty, fs::path link) : link_(std::move(link)) {
  auto port = tp::SerialPort::open(emulator_pty, tp::SerialConfig{});
  if (!port) throw std::runtime_error("glove cable: " + port.error().message);
  emulator_ = std::move(*port);
  plug();
}

GloveCable::~GloveCable() { unplug(); }

// The link goes first, as udev removes a device's link when it goes away: left behind, it names a /dev/pts/N that
// the kernel hands to the next pty opened on this host (under ctest -j2, another test's emulator or cable), and
// the daemon's reconnect would open that one, read that test's glove bytes and send that glove its handshake (a
// Ctrl-C stops it streaming), so each test's "uninterrupted" glove goes silent. Seen: a take with the glove's
// replies to a Ctrl-C and a ?S its own daemon never sent.
void GloveCable::unplug() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
  std::error_code ec;
  fs::remove(link_, ec);
  pty_.reset();  // the master closes: the daemon's port hangs up
}

void GloveCable::plug() {
  auto pty = tp::PtyPair::open();
  if (!pty) throw std::runtime_error("glove cable: " + pty.error().message);
  pty_ = std::move(*pty);
  pty_->set_write_timeout_ns(5 * core::kNsPerMs);
  const fs::path tmp = link_.string() + ".new";
  std::error_code ec;
  fs::remove(tmp, ec);
  fs::create_symlink(pty_->slave_path(), tmp);
  fs::rename(tmp, link_);  // atomic, as udev replaces its links
  emulator_->discard_input();  // what the glove sent while unplugged was never on this cable
  stop_.store(false);
  thread_ = std::thread([this] { forward(); });
}

std::int64_t GloveCable::take_longest_quiet_ns() { return longest_quiet_ns_.exchange(0); }

// Both ways until stopped, at the rig's real-time priority; each poll waits at most 5 ms so a stop is seen at once.
void GloveCable::forward() {
  (void)make_thread_realtime(kRigPriority);  // without it (not root) the cable may stall on a loaded host
  std::uint8_t buf[4096];
  core::Nanos last_in_ns = core::monotonic_now_ns();
  while (!stop_.load()) {
    pollfd fds[2] = {{emulator_->native_handle(), POLLIN, 0}, {pty_->native_handle(), POLLIN, 0}};
    if (::poll(fds, 2, 5) <= 0) continue;
    if (fds[0].revents & POLLIN) {
      auto r = emulator_->read_some(buf, 0);
      const core::Nanos now_ns = core::monotonic_now_ns();
      if (now_ns - last_in_ns > longest_quiet_ns_.load()) longest_quiet_ns_.store(now_ns - last_in_ns);
      last_in_ns = now_ns;
      if (r.status == tp::IoStatus::ok) (void)pty_->write_all(std::span(buf, r.bytes));
    }
    if (fds[1].revents & POLLIN) {
      auto r = pty_->read_some(buf, 0);
      if (r.status == tp::IoStatus::ok) (void)emulator_->write_all(std::span(buf, r.bytes));
    }
  }
}

}  // namespace graspd::e2e
