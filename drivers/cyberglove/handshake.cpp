// The CyberGlove start-up sequence, step by step, each failure naming the port, the step and the bytes both ways.
#include "drivers/cyberglove/handshake.hpp"

#include <algorithm>
#include <array>

#include "drivers/transport/capture.hpp"

namespace graspd::drivers::cyberglove {

namespace {
constexpr std::size_t kReceivedShown = 64;  // bytes of input quoted in an error message

std::string hex_or_nothing(const std::vector<std::uint8_t>& bytes) {
  if (bytes.empty()) return "(nothing)";
  std::string s = transport::to_hex(std::span<const std::uint8_t>(bytes.data(), std::min(bytes.size(), kReceivedShown)));
  if (bytes.size() > kReceivedShown) s += " ... (" + std::to_string(bytes.size()) + " bytes)";
  return s;
}

bool reply_answers(const OwnedReply& r, std::uint8_t command, std::uint8_t letter) {
  switch (command) {
    case '?': return (r.kind == ReplyKind::query || r.kind == ReplyKind::info) && r.letter == letter;
    case kCtrlC: return r.kind == ReplyKind::stop;
    case kCtrlR: return r.kind == ReplyKind::restart;
    case kHiresPrefix: return r.kind == ReplyKind::hires_ack && r.letter == letter;
    default: return r.kind == ReplyKind::echo && r.letter == command;
  }
}
}  // namespace

const char* error_meaning(std::uint8_t code) {
  switch (code) {
    case '?': return "unknown command";
    case 'n': return "bad number";
    case 's': return "sample rate too fast";
    case 'y': return "sync rate too fast";
    case 'g': return "glove not plugged in";
    default: return "unknown error";
  }
}

core::Error Handshake::failure(const char* step, const std::string& what) const {
  return core::make_error("cyberglove " + d_.port_name_ + ": start-up step " + step + ": " + what + "; sent " +
                          (sent_.empty() ? std::string("(nothing)") : transport::to_hex(sent_)) + "; received " +
                          hex_or_nothing(received_));
}

core::Result<OwnedReply> Handshake::transact(const std::vector<std::uint8_t>& cmd, std::uint8_t letter,
                                             const char* step, core::Nanos timeout_ns) {
  sent_ = cmd;
  received_.clear();
  d_.decoder_.expect_reply(cmd[0], letter);
  const auto w = d_.link_->write_all(cmd);
  if (w.status != transport::IoStatus::ok) return failure(step, std::string("write failed: ") + w.message);
  const core::Nanos deadline = d_.clock_.now_ns() + timeout_ns;
  d_.tap_ = &received_;
  while (true) {
    Event ev;
    const auto r = d_.pump(deadline, ev);
    if (r.status == transport::IoStatus::timeout) break;
    if (r.status != transport::IoStatus::ok) {
      d_.tap_ = nullptr;
      return failure(step, std::string("port ") + transport::to_string(r.status) + ": " + r.message);
    }
    if (ev.kind != EventKind::reply) continue;  // records from a glove still streaming: skip
    OwnedReply reply{ev.reply.kind, ev.reply.letter, {ev.reply.value.begin(), ev.reply.value.end()}};
    if (reply.kind == ReplyKind::error) {
      d_.tap_ = nullptr;
      return failure(step, std::string("glove answered e") + static_cast<char>(reply.letter) + " (" +
                               error_meaning(reply.letter) + ")");
    }
    if (reply_answers(reply, cmd[0], letter)) {
      d_.tap_ = nullptr;
      return reply;
    }
  }
  d_.tap_ = nullptr;
  return failure(step, "no reply within " + std::to_string(timeout_ns / core::kNsPerMs) + " ms");
}

core::Status Handshake::stop_and_drain() {
  sent_ = {kCtrlC};
  received_.clear();
  const auto w = d_.link_->write_all(sent_);
  if (w.status != transport::IoStatus::ok) return failure("0x03 (stop)", std::string("write failed: ") + w.message);
  // Records in flight and the 03 00 arrive during the settle time; all of it is thrown away undecoded.
  const core::Nanos deadline = d_.clock_.now_ns() + d_.config_.stop_settle_ns;
  std::array<std::uint8_t, 256> buf;
  for (core::Nanos now = d_.clock_.now_ns(); now < deadline; now = d_.clock_.now_ns()) {
    const auto r = d_.link_->read_some(buf, deadline - now);
    if (r.status == transport::IoStatus::gone || r.status == transport::IoStatus::error) {
      return failure("0x03 (stop)", std::string("port ") + transport::to_string(r.status) + ": " + r.message);
    }
  }
  d_.link_->discard_input();
  d_.clear_input();
  d_.decoder_.reset();
  return core::ok_status();
}

core::Status Handshake::query_status() {
  core::Error last{"", 0};
  for (int attempt = 0; attempt < std::max(1, d_.config_.status_attempts); ++attempt) {
    auto r = transact({'?', 'G'}, 'G', "?G (glove status)", d_.config_.reply_timeout_ns);
    if (!r) {
      last = r.error();
      continue;
    }
    const std::uint8_t v = r->value.empty() ? 0 : r->value[0];
    if ((v & 0x03) == 0x03) return core::ok_status();
    last = failure("?G (glove status)", "status " + std::to_string(v) + ", want 3 (initialised, glove plugged in)");
  }
  return last;
}

core::Status Handshake::restart_box() {
  auto r = transact({kCtrlR}, 0, "0x12 (Ctrl-R restart)", d_.config_.restart_timeout_ns);
  return r ? core::ok_status() : core::Status(r.error());
}

core::Result<std::uint8_t> Handshake::query_byte(std::uint8_t letter, const char* step) {
  auto r = transact({'?', letter}, letter, step, d_.config_.reply_timeout_ns);
  if (!r) return r.error();
  if (r->value.size() != 1) return failure(step, "reply has " + std::to_string(r->value.size()) + " value bytes, want 1");
  return r->value[0];
}

core::Status Handshake::set(std::vector<std::uint8_t> cmd, const char* step) {
  auto r = transact(cmd, 0, step, d_.config_.reply_timeout_ns);
  return r ? core::ok_status() : core::Status(r.error());
}

core::Status Handshake::start_stream() {
  GloveInfo& info = d_.info_;
  if (d_.config_.hires) {
    if (auto r = transact({kHiresPrefix, 'e', 'u'}, 'e', "1eu (USB streaming on)", d_.config_.reply_timeout_ns); !r)
      return r.error();
    info.format = RecordFormat{static_cast<int>(kHiresSensors), false, false, true};
    d_.decoder_.set_format(info.format);
    if (auto r = transact({kHiresPrefix, 'S'}, 'S', "1S (start hires stream)", d_.config_.reply_timeout_ns); !r)
      return r.error();
    info.period_ns = core::kNsPerSec / (30 * std::max(d_.config_.hires_multiplier, 1));  // 30 fps × m
  } else {
    info.format = RecordFormat{info.reported, d_.config_.timestamp, d_.config_.status, false};
    d_.decoder_.set_format(info.format);
    sent_ = {'S'};
    const auto w = d_.link_->write_all(sent_);
    if (w.status != transport::IoStatus::ok) return failure("S (stream)", std::string("write failed: ") + w.message);
  }
  d_.decoder_.expect_records();
  return core::ok_status();
}

core::Status Handshake::run() {
  if (auto s = stop_and_drain(); !s) return s;
  if (auto s = query_status(); !s) {
    const std::string first = s.error().message;
    if (auto rs = restart_box(); !rs) {
      // Some boxes do not answer Ctrl-R: ask again anyway; the message keeps both failures.
      if (auto again = query_status(); !again) return core::make_error(first + "; then " + rs.error().message +
                                                                      "; then " + again.error().message);
    } else if (auto again = query_status(); !again) {
      return core::make_error(first + "; after Ctrl-R restart: " + again.error().message);
    }
  }
  GloveInfo& info = d_.info_;
  auto sensors = query_byte('S', "?S (sensors in glove)");
  if (!sensors) return sensors.error();
  auto reported = query_byte('N', "?N (sensors reported)");
  if (!reported) return reported.error();
  auto hand = query_byte('R', "?R (hand)");
  if (!hand) return hand.error();
  if (*reported < 1 || *reported > static_cast<int>(kMaxSensors)) {
    return failure("?N (sensors reported)", "glove reports " + std::to_string(*reported) + " sensors, want 1.." +
                                                std::to_string(kMaxSensors));
  }
  info.sensors_in_glove = *sensors;
  info.reported = *reported;
  info.right_hand = *hand == 1;
  const auto words = period_words_for_hz(d_.config_.rate_hz);
  info.w1 = words.first;
  info.w2 = words.second;
  info.period_ns = period_ns(words.first, words.second);
  if (auto s = set(command_period(words.first, words.second), "T (sample period)"); !s) return s;
  if (auto s = set(command_flag('U', d_.config_.status), "U (status byte)"); !s) return s;
  if (auto s = set(command_flag('D', d_.config_.timestamp), "D (timestamp)"); !s) return s;
  if (d_.config_.filter) {
    if (auto s = set(command_flag('F', *d_.config_.filter), "F (filter)"); !s) return s;
  }
  return start_stream();
}

}  // namespace graspd::drivers::cyberglove
