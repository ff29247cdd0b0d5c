// CyberGlove driver: opening, streaming samples, silence and loss detection, reconnects with backoff, health.
#include "drivers/cyberglove/driver.hpp"

#include <algorithm>
#include <thread>

#include "drivers/cyberglove/handshake.hpp"

namespace graspd::drivers::cyberglove {

Driver::Driver(TransportOpener opener, DriverConfig config, const core::Clock& clock)
    : opener_(std::move(opener)), config_(std::move(config)), clock_(clock), in_(4096) {
  if (!config_.sleep) {
    config_.sleep = [](core::Nanos ns) { std::this_thread::sleep_for(std::chrono::nanoseconds(ns)); };
  }
}

core::Status Driver::open_and_configure() {
  streaming_ = false;
  link_.reset();
  auto opened = opener_();
  // The transport's words name the port, the step and the reason ("PORT: open: REASON"): only the driver is added.
  if (!opened) return core::make_error("cyberglove " + opened.error().message, opened.error().code);
  link_ = std::move(opened.value());
  port_name_ = link_->name();
  clear_input();
  if (auto s = Handshake(*this).run(); !s) return s;
  record_clock_ = RecordClock(info_.format.hires, config_.hires_multiplier);
  streaming_ = true;
  last_record_ns_ = clock_.now_ns();
  rate_window_start_ns_ = last_record_ns_;
  rate_window_records_ = 0;
  return core::ok_status();
}

core::Status Driver::start() { return open_and_configure(); }

std::string Driver::without_own_prefix(const std::string& message) const {
  const std::string own = "cyberglove " + port_name_ + ": ";
  if (message.starts_with(own)) return message.substr(own.size());
  if (message.starts_with("cyberglove ")) return message.substr(std::string("cyberglove ").size());
  return message;
}

void Driver::stop() {
  if (link_ && streaming_) {
    const std::uint8_t stop_byte[1] = {kCtrlC};
    (void)link_->write_all(stop_byte);
  }
  streaming_ = false;
  link_.reset();
}

core::Nanos Driver::silence_ns() const {
  return std::max(config_.min_silence_ns, config_.silence_periods * std::max<core::Nanos>(info_.period_ns, 1));
}

transport::IoResult Driver::pump(core::Nanos deadline_ns, Event& ev) {
  while (true) {
    // Always offered to the decoder first, even when empty: it may hold bytes to rescan.
    const std::size_t used = decoder_.next(std::span<const std::uint8_t>(in_.data() + in_pos_, in_len_ - in_pos_), ev);
    in_pos_ += used;
    if (ev.kind != EventKind::none) {
      transport::IoResult ok;
      ok.host_ns = in_host_ns_;
      return ok;
    }
    // Past the deadline (this thread ran late) the port is still polled once, without waiting: bytes that are
    // already there are records, not the device's silence.
    const core::Nanos now = clock_.now_ns();
    auto r = link_->read_some(in_, std::max<core::Nanos>(deadline_ns - now, 0));
    if (r.status != transport::IoStatus::ok) return r;
    in_pos_ = 0;
    in_len_ = r.bytes;
    in_host_ns_ = r.host_ns != 0 ? r.host_ns : clock_.now_ns();
    if (tap_ != nullptr && tap_->size() < 4096) tap_->insert(tap_->end(), in_.begin(), in_.begin() + r.bytes);
  }
}

void Driver::sync_counters() {
  const auto& c = decoder_.counters();
  health_.resyncs = c.resyncs;
  health_.bad_records = c.bad_records;
  health_.discarded_bytes = c.discarded_bytes;
}

void Driver::update_rate(core::Nanos now_ns) {
  ++rate_window_records_;
  const core::Nanos dt = now_ns - rate_window_start_ns_;
  if (dt >= core::kNsPerSec) {
    health_.rate_hz = static_cast<double>(rate_window_records_) * 1e9 / static_cast<double>(dt);
    rate_window_start_ns_ = now_ns;
    rate_window_records_ = 0;
  }
}

std::optional<GloveSample> Driver::take_record(const Record& r, core::Nanos host_ns) {
  GloveSample s;
  s.host_ns = host_ns;
  s.record = r;
  s.ticks = r.ticks;
  s.device_ns = record_clock_.device_ns(r);
  ++health_.records;
  if (r.error != 0) ++health_.errors;
  last_record_ns_ = clock_.now_ns();
  update_rate(host_ns);
  sync_counters();
  return s;
}

core::Status Driver::reconnect(const std::string& why) {
  core::Nanos backoff = config_.backoff_initial_ns;
  std::string last = why;
  for (int attempt = 1; attempt <= config_.max_reconnect_attempts; ++attempt) {
    link_.reset();
    config_.sleep(backoff);
    if (auto s = open_and_configure(); s) {
      ++health_.reconnects;
      return s;
    } else {
      last = without_own_prefix(s.error().message);
    }
    backoff = std::min(backoff * 2, config_.backoff_max_ns);
  }
  streaming_ = false;
  return core::make_error("cyberglove " + port_name_ + ": " + why + "; gave up after " +
                          std::to_string(config_.max_reconnect_attempts) + " reconnect attempts; last: " + last);
}

core::Result<std::optional<GloveSample>> Driver::next_sample(core::Nanos timeout_ns) {
  if (!streaming_ || !link_) return core::make_error("cyberglove " + port_name_ + ": not streaming (start() first)");
  const core::Nanos deadline = clock_.now_ns() + timeout_ns;
  while (true) {
    const core::Nanos silent_at = last_record_ns_ + silence_ns();
    Event ev;
    const auto r = pump(std::min(deadline, silent_at), ev);
    if (r.status == transport::IoStatus::ok) {
      if (ev.kind == EventKind::record) return take_record(ev.record, r.host_ns);
      if (ev.reply.kind == ReplyKind::error) ++health_.errors;
      continue;
    }
    std::string why;
    if (r.status == transport::IoStatus::timeout) {
      if (clock_.now_ns() < silent_at) return std::optional<GloveSample>{};
      ++health_.silences;
      why = "silence: no record for " + std::to_string(silence_ns() / core::kNsPerMs) + " ms";
    } else {
      why = std::string("port ") + transport::to_string(r.status) + (r.message.empty() ? "" : ": " + r.message);
    }
    sync_counters();
    if (auto s = reconnect(why); !s) return s.error();
    if (clock_.now_ns() >= deadline) return std::optional<GloveSample>{};
  }
}

}  // namespace graspd::drivers::cyberglove
