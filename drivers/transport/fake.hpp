// FakeByteTransport: a scripted, in-memory ByteTransport for driver unit tests, on a core::FakeClock so that
// timeouts advance the fake clock instead of sleeping.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <initializer_list>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/time.hpp"
#include "drivers/transport/transport.hpp"

namespace graspd::drivers::transport {

// Contract:
// - The input script is a queue of steps: bytes, gaps, gone, errors. read_some() takes from the front:
//   * bytes: returns up to into.size() of them (never more than one pushed block per read), host_ns = now;
//   * gap(ns): time passes with no input — if ns ≤ the read's timeout the clock advances by ns and the read goes
//     on to the next step, else the clock advances by the timeout, the gap shrinks by it, and the read times out;
//   * gone: this read and every later read or write returns gone, until reconnect();
//   * error(errno, message): this read returns IoStatus::error once.
//   With nothing queued a read advances the clock by its timeout and returns timeout (a negative timeout
//   counts as 0 here so a test never hangs).
// - write_all() records the bytes (writes()) and then calls the write hook, which may push input (answer a
//   command). fail_next_write() makes the next write return the given status instead (recorded nothing).
// - discard_input() drops queued byte blocks up to the first non-byte step (what had "arrived").
class FakeByteTransport final : public ByteTransport {
 public:
  using WriteHook = std::function<void(std::span<const std::uint8_t> written, FakeByteTransport& self)>;

  explicit FakeByteTransport(core::FakeClock& clock, std::string name = "fake");

  // Script.
  FakeByteTransport& push_bytes(std::span<const std::uint8_t> bytes);
  FakeByteTransport& push_bytes(std::initializer_list<std::uint8_t> bytes);
  FakeByteTransport& push_text(std::string_view text);  // the characters' bytes
  FakeByteTransport& push_gap(core::Nanos ns);
  FakeByteTransport& push_gone();
  FakeByteTransport& push_error(int error, std::string message);
  void on_write(WriteHook hook) { hook_ = std::move(hook); }
  void fail_next_write(IoStatus status, int error = 0, std::string message = "injected write failure");
  void reconnect();  // clears gone (and the queue), as a fresh open of the device would

  // Observation.
  const std::vector<std::vector<std::uint8_t>>& writes() const { return writes_; }
  std::vector<std::uint8_t> written_bytes() const;  // all writes concatenated
  void clear_writes() { writes_.clear(); }
  std::size_t queued_steps() const { return script_.size(); }
  std::size_t discards() const { return discards_; }
  std::size_t reads() const { return reads_; }
  bool is_gone() const { return gone_; }
  core::FakeClock& clock() { return clock_; }

  const std::string& name() const override { return name_; }
  IoResult read_some(std::span<std::uint8_t> into, core::Nanos timeout_ns) override;
  IoResult write_all(std::span<const std::uint8_t> bytes) override;
  void discard_input() override;

 private:
  enum class Kind { bytes, gap, gone, error };
  struct Step {
    Kind kind = Kind::bytes;
    std::vector<std::uint8_t> bytes;
    core::Nanos gap_ns = 0;
    int error = 0;
    std::string message;
  };
  IoResult gone_result(const char* op) const;
  core::FakeClock& clock_;
  std::string name_;
  std::deque<Step> script_;
  std::vector<std::vector<std::uint8_t>> writes_;
  WriteHook hook_;
  bool gone_ = false;
  bool fail_write_ = false;
  IoResult write_failure_;
  std::size_t discards_ = 0;
  std::size_t reads_ = 0;
};

}  // namespace graspd::drivers::transport
