// graspd_load: whole-daemon load. Starts graspd as a child on a glove and an exoskeleton pty pair that this tool
// writes itself (--tree sim: the simulated subject, and a tree built from simulated clips of other trials of that
// subject; --tree synthetic: the Gypsy's one reach and a tree of random walks far from it, the worst case);
// measures, for N subscribers on the Unix socket, the latency from the last byte of a glove record written to the
// pty to the prediction received by each subscriber (p50 / p99), then the daemon's CPU (% of one core,
// /proc/<pid>/stat) and peak RSS (VmHWM) with 10 subscribers. Every run is bounded in time and in predictions.
// Built only with -DGRASPD_BENCH=ON; never part of ctest.
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <thread>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "daemon/client.hpp"
#include "load_clock.hpp"
#include "load_devices.hpp"
#include "load_setup.hpp"
#include "load_subscribers.hpp"

namespace {

namespace fs = std::filesystem;
namespace v1 = graspd::v1;
using graspd::bench::LoadObject;
using graspd::bench::LoadSetup;
using graspd::bench::seconds_since;
using graspd::core::Nanos;

struct Args {
  std::vector<std::size_t> subscribers{1, 100, 1000};
  double seconds = 5.0;                 // per run
  std::uint64_t max_predictions = 500;  // per subscriber and run
  std::size_t tags = 100000;
  std::string tree = "sim";
  std::size_t cpu_subscribers = 10;
  double cpu_seconds = 10.0;
  std::string graspd = GRASPD_LOAD_GRASPD;
  std::string subject = GRASPD_LOAD_SUBJECT;
  std::string work = "/tmp/graspd-load";
  std::string io_uring = "on";          // graspd's server.io_uring
  std::string reader = "io_uring";      // how this tool's subscriber thread reads the ready sockets
  unsigned delivery_threads = 0;        // graspd's server.delivery_threads (0: its default, one per core but one)
};

// graspd as a child: started once, reaped once; alive() reports an exit as it happens.
class Child {
 public:
  Child(const std::vector<std::string>& argv, const fs::path& log) {
    pid_ = ::fork();
    if (pid_ == 0) {
      ::prctl(PR_SET_PDEATHSIG, SIGTERM);  // this tool killed (Ctrl-C): graspd does not outlive it
      std::FILE* f = std::fopen(log.c_str(), "w");
      if (f) {
        ::dup2(fileno(f), STDOUT_FILENO);
        ::dup2(fileno(f), STDERR_FILENO);
      }
      std::vector<char*> a;
      for (const auto& s : argv) a.push_back(const_cast<char*>(s.c_str()));
      a.push_back(nullptr);
      ::execv(a[0], a.data());
      ::_exit(127);
    }
    if (pid_ < 0) throw std::runtime_error("fork: cannot start " + argv[0]);
  }
  ~Child() { stop(); }
  pid_t pid() const { return pid_; }
  bool alive() {
    if (!exited_ && ::waitpid(pid_, &status_, WNOHANG) == pid_) exited_ = true;
    return !exited_;
  }
  // Throws, saying how graspd ended, when it is no longer running.
  void check(const std::string& during) {
    if (alive()) return;
    const std::string how = WIFEXITED(status_)     ? fmt::format("exited with status {}", WEXITSTATUS(status_))
                            : WIFSIGNALED(status_) ? fmt::format("was killed by signal {}", WTERMSIG(status_))
                                                   : std::string("stopped");
    throw std::runtime_error(fmt::format("graspd {} {}", how, during));
  }
  void stop() {
    if (!alive()) return;
    ::kill(pid_, SIGTERM);
    for (int i = 0; i < 500; ++i) {
      if (!alive()) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, &status_, 0);
    exited_ = true;
  }

 private:
  pid_t pid_ = -1;
  int status_ = 0;
  bool exited_ = false;
};

graspd::bench::Reader reader_of(const Args& a) {
  return a.reader == "read" ? graspd::bench::Reader::read : graspd::bench::Reader::io_uring;
}

// utime + stime of /proc/<pid>/stat, or of a thread's /proc/<pid>/task/<tid>/stat
double cpu_seconds_at(const std::string& stat_path) {
  std::ifstream in(stat_path);
  std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::istringstream rest(s.substr(s.rfind(')') + 2));
  std::string field;
  unsigned long long utime = 0, stime = 0;
  for (int i = 3; i <= 15 && rest >> field; ++i) {
    if (i == 14) utime = std::stoull(field);
    if (i == 15) stime = std::stoull(field);
  }
  return static_cast<double>(utime + stime) / static_cast<double>(::sysconf(_SC_CLK_TCK));
}

double cpu_seconds_of(pid_t pid) { return cpu_seconds_at(fmt::format("/proc/{}/stat", pid)); }

// CPU seconds by thread name (graspd names its threads: io, deliver, dev <name>, rec-tick; daemon/thread_name.hpp).
std::map<std::string, double> thread_cpu_of(pid_t pid) {
  std::map<std::string, double> out;
  std::error_code ec;
  for (const auto& t : fs::directory_iterator(fmt::format("/proc/{}/task", pid), ec)) {
    std::ifstream comm(t.path() / "comm");
    std::string name;
    std::getline(comm, name);
    out[name] += cpu_seconds_at((t.path() / "stat").string());
  }
  return out;
}

// "io 0.05 s, dev glove 0.08 s, ..." for the CPU each thread name used between two readings.
std::string thread_cpu_text(const std::map<std::string, double>& before, const std::map<std::string, double>& after) {
  std::string s;
  for (const auto& [name, cpu] : after) {
    const auto b = before.find(name);
    const double used = cpu - (b == before.end() ? 0.0 : b->second);
    s += fmt::format("{}{} {:.2f} s", s.empty() ? "" : ", ", name, used);
  }
  return s;
}

std::string status_field(pid_t pid, const std::string& key) {
  std::ifstream in(fmt::format("/proc/{}/status", pid));
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(key + ":", 0) == 0) return " " + line.substr(line.find_first_not_of(" \t", key.size() + 1));
  }
  return "?";
}

std::string loadavg() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return a + " " + b + " " + c;
}

double percentile_ms(std::vector<Nanos> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
  return static_cast<double>(v[k]) / 1e6;
}

void write_config(const Args& a, const graspd::bench::LoadDevices& d, const std::string& tree, const fs::path& sock) {
  std::ofstream(fs::path(a.work) / "graspd.toml")
      << "[server]\nlog_level = \"warn\"\nio_uring = " << (a.io_uring == "on" ? "true" : "false")
      << "\ndelivery_threads = " << a.delivery_threads
      << "\nmax_clients = " << (*std::max_element(a.subscribers.begin(), a.subscribers.end()) + 16)
      << "\n[listen.unix]\npath = \"" << sock.string() << "\"\ngroup = \"\"\n[listen.tcp]\nenabled = false\n"
      << "[files]\nsubject = \"" << a.subject << "\"\ntree = \"" << tree << "\"\n[recorder]\nclips_dir = \""
      << a.work << "/clips\"\n[[device]]\nname = \"glove\"\nkind = \"cyberglove\"\nrate_hz = 120\npath = \"" << d.glove_path()
      << "\"\n[[device]]\nname = \"exo\"\nkind = \"gypsy\"\npath = \"" << d.exo_path() << "\"\n";
}

void set_object(const std::string& address, const LoadObject& object) {
  auto c = graspd::daemon::Client::connect(address);
  if (!c) throw std::runtime_error(c.error().message);
  v1::ClientMessage m;
  auto* o = m.mutable_set_object();
  o->set_name(object.name);
  o->mutable_center()->set_x(object.center_m.x);
  o->mutable_center()->set_y(object.center_m.y);
  o->mutable_center()->set_z(object.center_m.z);
  o->mutable_size()->set_x(object.size_m.x);
  o->mutable_size()->set_y(object.size_m.y);
  o->mutable_size()->set_z(object.size_m.z);
  o->set_margin_m(object.margin_m);
  auto r = c->request(m);
  if (!r) throw std::runtime_error("set_object: " + r.error().message);
  if (r->reply().has_error()) throw std::runtime_error("set_object refused: " + r->reply().error().message());
  std::cout << fmt::format("object: {}, centre {:.3f},{:.3f},{:.3f} m, size {:.3f},{:.3f},{:.3f} m, margin {:.2f} m\n",
                           object.name, object.center_m.x, object.center_m.y, object.center_m.z, object.size_m.x,
                           object.size_m.y, object.size_m.z, object.margin_m);
}

// Where the time goes: the device path (record written -> graspd read it), graspd's pipeline (read -> published,
// the prediction's latency_ns) and delivery (published -> received: fan-out, socket, this client); and the first
// and last tenth of subscribers in connection order (graspd writes to them in that order).
void print_breakdown(const graspd::bench::LoadSubscribers& subs) {
  std::vector<Nanos> device, daemon, delivery, first, last;
  const std::size_t tenth = std::max<std::size_t>(1, subs.count() / 10);
  for (const auto& s : subs.samples()) {
    daemon.push_back(s.daemon_ns);
    if (s.device_ns >= 0) {
      device.push_back(s.device_ns);
      delivery.push_back(s.total_ns - s.device_ns - s.daemon_ns);
    }
    if (s.subscriber < tenth) first.push_back(s.total_ns);
    if (s.subscriber >= subs.count() - tenth) last.push_back(s.total_ns);
  }
  auto pair = [](const std::vector<Nanos>& v) {
    return v.empty() ? std::string("n/a") : fmt::format("{:.3f}/{:.3f}", percentile_ms(v, 0.5), percentile_ms(v, 0.99));
  };
  const auto share = [&subs](std::uint64_t k) {
    return subs.predictions() ? 100.0 * static_cast<double>(k) / static_cast<double>(subs.predictions()) : 0.0;
  };
  const auto& z = subs.zones();
  std::cout << fmt::format("        p50/p99 ms: device path {}, pipeline {}, delivery {}; first {} subscribers p99 "
                           "{:.3f}, last {} p99 {:.3f}; {:.1f} % fallback; zones far/near/inside {:.1f}/{:.1f}/{:.1f} "
                           "%{}\n",
                           pair(device), pair(daemon), pair(delivery), tenth, percentile_ms(first, 0.99), tenth,
                           percentile_ms(last, 0.99), share(subs.fallbacks()), share(z[1]), share(z[2]), share(z[3]),
                           subs.malformed() ? fmt::format(" ({} malformed frames)", subs.malformed()) : "");
}

// One latency run with n subscribers: until seconds pass or every subscriber had max_predictions.
void latency_run(const Args& a, const fs::path& sock, const graspd::bench::LoadDevices& d, std::size_t n,
                 Child& graspd) {
  const std::string during = fmt::format("during the run with {} subscribers", n);
  graspd.check(during);
  graspd::bench::LoadSubscribers subs(sock.string(), n, d, reader_of(a));
  subs.start(graspd::core::monotonic_now_ns() + 500 * graspd::core::kNsPerMs);  // 0.5 s warm-up, not counted
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  // graspd's CPU time per glove record over the counted part: its cost per event, all n writes included. Unlike
  // the latency it does not wait on the scheduler, so it compares builds on a machine that is not quiet.
  const double cpu0 = cpu_seconds_of(graspd.pid());
  const std::uint64_t g0 = d.glove_records();
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(a.seconds);
  while (std::chrono::steady_clock::now() < end && subs.predictions() < n * a.max_predictions) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    graspd.check(during);
  }
  const double cpu_s = cpu_seconds_of(graspd.pid()) - cpu0;
  const std::uint64_t records = d.glove_records() - g0;
  subs.stop();
  const auto& l = subs.latencies();
  std::cout << fmt::format("N={:<5} predictions {:>8}  p50 {:.3f} ms  p99 {:.3f} ms  max {:.3f} ms  (unmatched {}, "
                           "closed {}; loadavg {})\n",
                           n, l.size(), percentile_ms(l, 0.5), percentile_ms(l, 0.99), percentile_ms(l, 1.0),
                           subs.unmatched(), subs.closed(), loadavg());
  std::cout << fmt::format("        graspd CPU {:.1f} us per glove record ({:.2f} s over {} records; clock ticks of "
                           "10 ms, so short runs are coarse); this tool read {} sockets in {} system calls ({})\n",
                           records ? 1e6 * cpu_s / static_cast<double>(records) : 0.0, cpu_s, records, subs.reads(),
                           subs.read_calls(), a.reader);
  print_breakdown(subs);
}

void cpu_run(const Args& a, const fs::path& sock, const graspd::bench::LoadDevices& d, Child& child) {
  const std::string during = "during the CPU/RSS run";
  child.check(during);
  const pid_t graspd = child.pid();
  graspd::bench::LoadSubscribers subs(sock.string(), a.cpu_subscribers, d, reader_of(a));
  subs.start();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  child.check(during);
  const double cpu0 = cpu_seconds_of(graspd);
  const auto threads0 = thread_cpu_of(graspd);
  const auto t0 = std::chrono::steady_clock::now();
  const std::uint64_t g0 = d.glove_records(), e0 = d.exo_frames();
  for (double left = a.cpu_seconds; left > 0.0; left = a.cpu_seconds - seconds_since(t0)) {
    std::this_thread::sleep_for(std::chrono::duration<double>(std::min(left, 0.1)));
    child.check(during);
  }
  const double wall = seconds_since(t0);
  const double cpu = cpu_seconds_of(graspd) - cpu0;
  const auto threads1 = thread_cpu_of(graspd);
  subs.stop();
  std::cout << fmt::format("CPU with {} subscribers: {:.2f} % of one core over {:.1f} s (glove {:.1f} Hz, exo {:.1f} "
                           "Hz, {} predictions); VmHWM{} VmRSS{} (RssAnon{}, RssFile{}: the mapped tree, graspd and its "
                           "libraries) (loadavg {})\n",
                           a.cpu_subscribers, 100.0 * cpu / wall, wall,
                           static_cast<double>(d.glove_records() - g0) / wall,
                           static_cast<double>(d.exo_frames() - e0) / wall, subs.predictions(),
                           status_field(graspd, "VmHWM"), status_field(graspd, "VmRSS"), status_field(graspd, "RssAnon"),
                           status_field(graspd, "RssFile"), loadavg());
  std::cout << "        by thread: " << thread_cpu_text(threads0, threads1) << "\n";
}

// graspd's socket, or why it is not there within 10 s.
void wait_for_socket(const fs::path& sock, Child& graspd) {
  for (int i = 0; i < 400 && !fs::exists(sock); ++i) {
    graspd.check("before its socket appeared");
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
  }
  if (!fs::exists(sock)) throw std::runtime_error("graspd made no socket at " + sock.string() + " within 10 s");
}

void measure(const Args& a, const LoadSetup& setup, graspd::bench::LoadDevices& devices, Child& graspd,
             const fs::path& sock) {
  wait_for_socket(sock, graspd);
  set_object("unix:" + sock.string(), setup.object);
  std::this_thread::sleep_for(std::chrono::seconds(2));  // devices connect and stream, the tree's pages warm
  graspd.check("after the object was set");
  std::cout << fmt::format("devices: {}; glove {} records, exo {} frames written so far\n", devices.motion().describe(),
                           devices.glove_records(), devices.exo_frames());
  for (std::size_t n : a.subscribers) latency_run(a, sock, devices, n, graspd);
  cpu_run(a, sock, devices, graspd);
  if (devices.hand_failures()) {
    std::cout << fmt::format("warning: {} glove records went out with the emulator's own values (the subject's hand "
                             "could not be written into them)\n", devices.hand_failures());
  }
}

int run(const Args& a) {
  rlimit nofile{8192, 8192};
  (void)::setrlimit(RLIMIT_NOFILE, &nofile);  // 1000 subscribers: the tool's and graspd's sockets
  (void)::signal(SIGPIPE, SIG_IGN);            // a graspd that died: a write fails, it does not kill the tool
  fs::remove_all(a.work);
  fs::create_directories(a.work);
  std::cout << fmt::format("machine: nproc {}, loadavg {}; --tree {}, --io-uring {}, --reader {}, --delivery-threads {}\n",
                           std::thread::hardware_concurrency(), loadavg(), a.tree, a.io_uring, a.reader,
                           a.delivery_threads);
  LoadSetup setup;
  try {
    setup = a.tree == "sim" ? graspd::bench::sim_setup(a.work, a.tags, a.subject)
                            : graspd::bench::synthetic_setup(a.work, a.tags);
  } catch (const std::exception& e) {
    std::cerr << "graspd_load: --tree " << a.tree << ": " << e.what() << "\n";
    return 1;
  }
  graspd::bench::LoadDevices devices(std::move(setup.motion));
  devices.start();
  const fs::path sock = fs::path(a.work) / "graspd.sock";
  write_config(a, devices, setup.tree_path, sock);
  int rc = 0;
  {
    Child graspd({a.graspd, "--config", (fs::path(a.work) / "graspd.toml").string()}, fs::path(a.work) / "graspd.log");
    try {
      measure(a, setup, devices, graspd, sock);
    } catch (const std::exception& e) {
      std::cerr << "graspd_load: " << e.what() << " (graspd log: " << a.work << "/graspd.log)\n";
      rc = 1;
    }
  }  // graspd stopped (SIGTERM, then SIGKILL after 5 s)
  devices.stop();
  return rc;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  CLI::App app{"graspd_load: latency (glove record written -> prediction received) for N subscribers, then CPU "
               "and VmHWM of graspd with a few subscribers; graspd runs as a child on ptys this tool writes."};
  app.add_option("--subscribers", a.subscribers, "Subscriber counts, one latency run each")->delimiter(',')->capture_default_str();
  app.add_option("--seconds", a.seconds, "Longest latency run")->capture_default_str()->check(CLI::Range(0.5, 120.0));
  app.add_option("--max-predictions", a.max_predictions, "A run ends when every subscriber had this many")->capture_default_str();
  app.add_option("--tags", a.tags, "Tags in the tree")->capture_default_str();
  app.add_option("--tree", a.tree,
                 "sim: the devices play the simulated subject (--subject, its default object, 12 trials looping) "
                 "and the tree is built from simulated clips of other trials of that subject, as graspd would "
                 "record them; synthetic: the Gypsy's one raised-cosine reach and a tree of random walks far from "
                 "it (the worst case: most predictions fall back)")
      ->capture_default_str()->check(CLI::IsMember({"sim", "synthetic"}));
  app.add_option("--cpu-subscribers", a.cpu_subscribers, "Subscribers during the CPU/RSS run")->capture_default_str();
  app.add_option("--cpu-seconds", a.cpu_seconds, "Length of the CPU/RSS run")->capture_default_str()->check(CLI::Range(1.0, 120.0));
  app.add_option("--graspd", a.graspd, "The graspd binary")->capture_default_str();
  app.add_option("--subject", a.subject, "Subject file: graspd's fusion calibration and, with --tree sim, the "
                 "simulated subject")->capture_default_str();
  app.add_option("--work", a.work, "Scratch directory (recreated)")->capture_default_str();
  app.add_option("--io-uring", a.io_uring, "graspd's server.io_uring: on = an event's writes to all clients in one "
                 "io_uring call, off = one send(2) per client")->capture_default_str()->check(CLI::IsMember({"on", "off"}));
  app.add_option("--delivery-threads", a.delivery_threads, "graspd's server.delivery_threads (0: graspd's default, "
                 "one per core but one, at least 1)")->capture_default_str()->check(CLI::Range(0u, 4u));
  app.add_option("--reader", a.reader, "How this tool's one subscriber thread reads the sockets epoll reports "
                 "ready: read = one read(2) each, io_uring = all of them in one io_uring call (at 1000 subscribers "
                 "on two cores the read(2) loop, not graspd, sets the pace)")
      ->capture_default_str()->check(CLI::IsMember({"read", "io_uring"}));
  CLI11_PARSE(app, argc, argv);
  return run(a);
}
