// The two ways a Gypsy driver reads: a serial byte stream through SerialDecoder, CAN frames through
// CanReassembler. Both keep their codec across reconnects so counter gaps across a loss are still seen.
#include <array>
#include <utility>

#include <spdlog/spdlog.h>

#include "drivers/gypsy/driver.hpp"
#include "drivers/transport/capture.hpp"

namespace graspd::drivers::gypsy {

namespace {

class SerialLink final : public Link {
 public:
  SerialLink(ByteOpener opener, bool flush_on_open) : opener_(std::move(opener)), flush_on_open_(flush_on_open) {}

  core::Status open() override {
    auto r = opener_();
    if (!r) return r.error();
    port_ = std::move(r.value());
    name_ = port_->name();
    if (flush_on_open_) port_->discard_input();
    dec_.reset_stream();
    return core::ok_status();
  }

  transport::IoResult read(core::Nanos timeout_ns, const OnFrame& on_frame) override {
    transport::IoResult r = port_->read_some(buf_, timeout_ns);
    if (r.status != transport::IoStatus::ok) return r;
    const std::span<const std::uint8_t> got(buf_.data(), r.bytes);
    if (spdlog::should_log(spdlog::level::trace)) {
      spdlog::trace("gypsy {}: < {}", port_->name(), transport::to_hex(got));
    }
    dec_.feed(got, [&](const Frame& f, std::uint32_t lost) { on_frame(f, lost, r.host_ns); });
    return r;
  }

  void close() override {
    dec_.finish();
    port_.reset();
  }
  bool is_open() const override { return port_ != nullptr; }
  std::string port() const override { return name_; }

  void fill(Health& h) const override {
    const SerialStats& s = dec_.stats();
    h.resyncs = s.resyncs;
    h.discarded_bytes = s.discarded_bytes;
    h.bad_frames = s.bad_frames;
    h.gaps = dec_.counters().gaps;
    h.lost_frames = dec_.counters().lost_frames;
  }

 private:
  ByteOpener opener_;
  bool flush_on_open_ = true;
  std::unique_ptr<transport::ByteTransport> port_;
  std::string name_;  // port_'s name, kept after the close
  SerialDecoder dec_;
  std::array<std::uint8_t, 512> buf_{};
};

class CanLink final : public Link {
 public:
  CanLink(CanOpener opener, CanConfig config) : opener_(std::move(opener)), asm_(config) {}

  core::Status open() override {
    auto r = opener_();
    if (!r) return r.error();
    bus_ = std::move(r.value());
    name_ = bus_->name();
    asm_.reset_stream();
    return core::ok_status();
  }

  transport::IoResult read(core::Nanos timeout_ns, const OnFrame& on_frame) override {
    transport::CanFrame in;
    transport::IoResult r = bus_->read_frame(in, timeout_ns);
    if (r.status != transport::IoStatus::ok) return r;
    CanRecord rec;
    rec.id = in.id;
    rec.extended = in.extended;
    rec.dlc = std::min<std::uint8_t>(in.dlc, 8);
    rec.data = in.data;
    if (spdlog::should_log(spdlog::level::trace)) {
      spdlog::trace("gypsy {}: < {:03X}#{}", bus_->name(), rec.id,
                    transport::to_hex({rec.data.data(), rec.dlc}));
    }
    Frame f;
    const CanReassembler::Step s = asm_.feed(rec, f);
    if (s.frame) on_frame(f, s.lost_before, in.host_ns);
    return r;
  }

  void close() override {
    asm_.finish();
    bus_.reset();
  }
  bool is_open() const override { return bus_ != nullptr; }
  std::string port() const override { return name_; }

  void fill(Health& h) const override {
    const CanStats& s = asm_.stats();
    h.resyncs = s.bad_frames;
    h.discarded_bytes = s.discarded_bytes;
    h.bad_frames = s.bad_frames;
    h.gaps = asm_.counters().gaps;
    h.lost_frames = asm_.counters().lost_frames;
  }

 private:
  CanOpener opener_;
  std::unique_ptr<transport::CanTransport> bus_;
  std::string name_;  // bus_'s name, kept after the close
  CanReassembler asm_;
};

}  // namespace

std::unique_ptr<Link> make_serial_link(ByteOpener opener, bool flush_on_open) {
  return std::make_unique<SerialLink>(std::move(opener), flush_on_open);
}

std::unique_ptr<Link> make_can_link(CanOpener opener, CanConfig config) {
  return std::make_unique<CanLink>(std::move(opener), config);
}

}  // namespace graspd::drivers::gypsy
