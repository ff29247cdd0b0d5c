// FakeByteTransport: scripted input on a FakeClock, recorded writes, a write hook (see fake.hpp).
#include "drivers/transport/fake.hpp"

#include <algorithm>
#include <cerrno>

namespace graspd::drivers::transport {

FakeByteTransport::FakeByteTransport(core::FakeClock& clock, std::string name)
    : clock_(clock), name_(std::move(name)) {}

FakeByteTransport& FakeByteTransport::push_bytes(std::span<const std::uint8_t> bytes) {
  if (bytes.empty()) return *this;
  Step s;
  s.bytes.assign(bytes.begin(), bytes.end());
  script_.push_back(std::move(s));
  return *this;
}

FakeByteTransport& FakeByteTransport::push_bytes(std::initializer_list<std::uint8_t> bytes) {
  return push_bytes(std::span<const std::uint8_t>(bytes.begin(), bytes.size()));
}

FakeByteTransport& FakeByteTransport::push_text(std::string_view text) {
  const auto* p = reinterpret_cast<const std::uint8_t*>(text.data());
  return push_bytes(std::span<const std::uint8_t>(p, text.size()));
}

FakeByteTransport& FakeByteTransport::push_gap(core::Nanos ns) {
  if (ns <= 0) return *this;
  Step s;
  s.kind = Kind::gap;
  s.gap_ns = ns;
  script_.push_back(std::move(s));
  return *this;
}

FakeByteTransport& FakeByteTransport::push_gone() {
  Step s;
  s.kind = Kind::gone;
  script_.push_back(std::move(s));
  return *this;
}

FakeByteTransport& FakeByteTransport::push_error(int error, std::string message) {
  Step s;
  s.kind = Kind::error;
  s.error = error;
  s.message = std::move(message);
  script_.push_back(std::move(s));
  return *this;
}

void FakeByteTransport::fail_next_write(IoStatus status, int error, std::string message) {
  fail_write_ = true;
  write_failure_ = IoResult{};
  write_failure_.status = status;
  write_failure_.error = error;
  write_failure_.message = name_ + ": write: " + message;
}

void FakeByteTransport::reconnect() {
  gone_ = false;
  script_.clear();
}

IoResult FakeByteTransport::gone_result(const char* op) const {
  IoResult r;
  r.status = IoStatus::gone;
  r.error = ENODEV;
  r.message = name_ + ": " + op + ": device gone (scripted)";
  return r;
}

IoResult FakeByteTransport::read_some(std::span<std::uint8_t> into, core::Nanos timeout_ns) {
  ++reads_;
  core::Nanos budget = timeout_ns < 0 ? 0 : timeout_ns;
  while (!gone_ && !script_.empty()) {
    Step& s = script_.front();
    switch (s.kind) {
      case Kind::bytes: {
        IoResult r;
        const std::size_t n = std::min(into.size(), s.bytes.size());
        std::copy_n(s.bytes.begin(), n, into.begin());
        s.bytes.erase(s.bytes.begin(), s.bytes.begin() + static_cast<std::ptrdiff_t>(n));
        if (s.bytes.empty()) script_.pop_front();
        r.bytes = n;
        r.host_ns = clock_.now_ns();
        return r;
      }
      case Kind::gap:
        if (s.gap_ns > budget) {
          clock_.advance(budget);
          s.gap_ns -= budget;
          return IoResult{IoStatus::timeout, 0, 0, 0, {}};
        }
        clock_.advance(s.gap_ns);
        budget -= s.gap_ns;
        script_.pop_front();
        break;
      case Kind::gone:
        script_.pop_front();
        gone_ = true;
        break;
      case Kind::error: {
        IoResult r;
        r.status = IoStatus::error;
        r.error = s.error;
        r.message = name_ + ": read: " + s.message;
        script_.pop_front();
        return r;
      }
    }
  }
  if (gone_) return gone_result("read");
  clock_.advance(budget);
  return IoResult{IoStatus::timeout, 0, 0, 0, {}};
}

IoResult FakeByteTransport::write_all(std::span<const std::uint8_t> bytes) {
  if (gone_) return gone_result("write");
  if (fail_write_) {
    fail_write_ = false;
    return write_failure_;
  }
  writes_.emplace_back(bytes.begin(), bytes.end());
  if (hook_) hook_(bytes, *this);
  IoResult r;
  r.bytes = bytes.size();
  return r;
}

void FakeByteTransport::discard_input() {
  ++discards_;
  while (!script_.empty() && script_.front().kind == Kind::bytes) script_.pop_front();
}

std::vector<std::uint8_t> FakeByteTransport::written_bytes() const {
  std::vector<std::uint8_t> out;
  for (const auto& w : writes_) out.insert(out.end(), w.begin(), w.end());
  return out;
}

}  // namespace graspd::drivers::transport
