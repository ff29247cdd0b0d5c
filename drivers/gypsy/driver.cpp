// Gypsy driver life cycle: open, stream, silence, loss, reopen with backoff; frames → core::ExoSample.
#include "drivers/gypsy/driver.hpp"

#include <algorithm>
#include <utility>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

namespace graspd::drivers::gypsy {

const char* to_string(LinkState s) {
  switch (s) {
    case LinkState::closed: return "closed";
    case LinkState::opened: return "opened";
    case LinkState::streaming: return "streaming";
    case LinkState::silent: return "silent";
  }
  return "?";
}

Driver::Driver(std::string device, std::unique_ptr<Link> link, DriverConfig config, const core::Clock& clock,
               transport::Sleeper sleeper)
    : link_(std::move(link)), config_(config), clock_(clock), sleeper_(std::move(sleeper)) {
  health_.device = std::move(device);
  config_.nominal_rate_hz = std::max(1, config_.nominal_rate_hz);
  frame_clock_ = FrameClock(config_.nominal_rate_hz);
}

Driver::~Driver() = default;

std::unique_ptr<Driver> Driver::serial(std::string device, ByteOpener opener, DriverConfig config,
                                       const core::Clock& clock, transport::Sleeper sleeper) {
  return std::make_unique<Driver>(std::move(device), make_serial_link(std::move(opener), config.flush_on_open), config, clock,
                                  std::move(sleeper));
}

std::unique_ptr<Driver> Driver::can(std::string device, CanOpener opener, DriverConfig config,
                                    const core::Clock& clock, transport::Sleeper sleeper) {
  return std::make_unique<Driver>(std::move(device), make_can_link(std::move(opener), config.can), config, clock,
                                  std::move(sleeper));
}

const Health& Driver::health() const {
  link_->fill(health_);
  return health_;
}

void Driver::schedule_reopen(core::Nanos now_ns) {
  backoff_ns_ = backoff_ns_ == 0 ? config_.backoff_initial_ns : std::min(2 * backoff_ns_, config_.backoff_max_ns);
  next_open_ns_ = now_ns + backoff_ns_;
}

namespace {

// The open's error names the port, the step and the reason ("PORT: open: REASON"): only "gypsy DEVICE" is added,
// and the device only when the error does not start with it (graspctl names the device by its port).
std::string open_error_text(const std::string& device, const std::string& error) {
  if (error.starts_with(device + ": ")) return "gypsy " + error;
  return "gypsy " + device + ": " + error;
}

}  // namespace

std::string Driver::who() const {
  const std::string port = link_->port();
  if (port.empty() || port == health_.device) return "gypsy " + health_.device;
  return "gypsy " + health_.device + " (" + port + ")";
}

void Driver::try_open() {
  const core::Nanos now = clock_.now_ns();
  const core::Status st = link_->open();
  if (!st) {
    ++health_.open_failures;
    health_.last_error = open_error_text(health_.device, st.error().message);
    schedule_reopen(now);
    spdlog::warn("{}; next attempt in {} ms", health_.last_error, backoff_ns_ / core::kNsPerMs);
    return;
  }
  if (lost_since_open_) {
    ++health_.reconnects;
    lost_since_open_ = false;
    if (silence_log_.silences() > 0) {
      spdlog::debug("{}: reopened after {} silences, no frame yet", who(), silence_log_.silences());
    } else {
      spdlog::info("{}: reconnected", who());
    }
  } else {
    spdlog::info("{}: open", who());
  }
  health_.state = LinkState::opened;
  last_activity_ns_ = now;
}

// A silence that lasted reopen_after_silence_ns is logged at debug: the silence log (check_silence) speaks for it.
void Driver::on_loss(const std::string& why, bool silence) {
  link_->close();
  health_.state = LinkState::closed;
  health_.last_error = "gypsy " + health_.device + ": " + why;
  lost_since_open_ = true;
  schedule_reopen(clock_.now_ns());
  if (silence) {
    spdlog::debug("{}; reopening in {} ms", health_.last_error, backoff_ns_ / core::kNsPerMs);
  } else {
    spdlog::warn("{}; reopening in {} ms", health_.last_error, backoff_ns_ / core::kNsPerMs);
  }
}

void Driver::close() {
  if (link_->is_open()) link_->close();
  health_.state = LinkState::closed;
}

void Driver::update_rate(core::Nanos host_ns) {
  if (rate_window_start_ns_ < 0 || host_ns < rate_window_start_ns_) {
    rate_window_start_ns_ = host_ns;
    rate_window_frames_ = 0;
    return;
  }
  ++rate_window_frames_;
  const core::Nanos span = host_ns - rate_window_start_ns_;
  if (span >= core::kNsPerSec) {
    health_.rate_hz = static_cast<double>(rate_window_frames_) * 1e9 / static_cast<double>(span);
    rate_window_start_ns_ = host_ns;
    rate_window_frames_ = 0;
  }
}

void Driver::deliver(const Frame& f, std::uint32_t /*lost_before*/, core::Nanos host_ns, const SampleSink& sink) {
  const core::ExoSample s = frame_clock_.sample(f, host_ns);
  ++health_.frames;
  health_.last_frame_ns = host_ns;
  health_.state = LinkState::streaming;
  last_activity_ns_ = clock_.now_ns();
  if (auto line = silence_log_.frame(last_activity_ns_)) spdlog::info("{}: {}", who(), *line);
  health_.silences_since_frame = 0;
  backoff_ns_ = 0;
  update_rate(host_ns);
  if (sink) sink(s);
}

void Driver::check_silence(core::Nanos now_ns) {
  const core::Nanos quiet = now_ns - last_activity_ns_;
  if (health_.state != LinkState::silent && quiet >= config_.silence_ns) {
    health_.state = LinkState::silent;
    ++health_.silences;
    health_.rate_hz = 0.0;
    rate_window_start_ns_ = -1;
    if (auto line = silence_log_.silent(last_activity_ns_, now_ns)) {
      if (silence_log_.silences() == 1) {
        *line += fmt::format("; the port is reopened after each {:.1f} s of silence",
                             static_cast<double>(config_.reopen_after_silence_ns) / 1e9);
      }
      spdlog::warn("{}: {}", who(), *line);
    }
    health_.silences_since_frame = silence_log_.silences();
  }
  if (health_.state == LinkState::silent && quiet >= config_.reopen_after_silence_ns) {
    on_loss("silent for " + std::to_string(quiet / core::kNsPerMs) + " ms", /*silence=*/true);
  }
}

void Driver::poll_once(const SampleSink& sink) {
  if (!link_->is_open()) {
    const core::Nanos now = clock_.now_ns();
    if (now < next_open_ns_) {
      sleeper_(std::min(next_open_ns_ - now, config_.read_timeout_ns));
      return;
    }
    try_open();
    return;
  }
  const transport::IoResult r = link_->read(
      config_.read_timeout_ns,
      [&](const Frame& f, std::uint32_t lost, core::Nanos host_ns) { deliver(f, lost, host_ns, sink); });
  if (r.status == transport::IoStatus::gone) {
    on_loss("gone: " + r.message);
    return;
  }
  if (r.status == transport::IoStatus::error) {
    on_loss("read failed: " + r.message);
    return;
  }
  check_silence(clock_.now_ns());
}

void Driver::run_for(core::Nanos budget_ns, const SampleSink& sink) {
  const core::Nanos end = clock_.now_ns() + budget_ns;
  while (clock_.now_ns() < end) poll_once(sink);
}

}  // namespace graspd::drivers::gypsy
