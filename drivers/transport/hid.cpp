// HidTransport: input/output reports of one HID device as a ByteTransport (see hid.hpp).
#include "drivers/transport/hid.hpp"

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstdio>

namespace graspd::drivers::transport {
namespace {

std::string ids(std::uint16_t vid, std::uint16_t pid) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%04x:%04x", vid, pid);
  return buf;
}

int timeout_ms(core::Nanos ns) {
  if (ns < 0) return -1;
  const core::Nanos ms = (ns + core::kNsPerMs - 1) / core::kNsPerMs;
  return ms > INT_MAX ? INT_MAX : static_cast<int>(ms);
}

core::Result<HidDeviceInfo> choose(HidBackend& backend, const HidSelector& sel) {
  const std::string want = ids(sel.vendor_id, sel.product_id) + (sel.serial_number ? " serial " + *sel.serial_number : "");
  auto list = backend.enumerate(sel.vendor_id, sel.product_id);
  if (!list) return core::make_error("hid " + want + ": enumerate: " + list.error().message, list.error().code);
  for (const auto& d : *list) {
    if (sel.serial_number && d.serial_number != *sel.serial_number) continue;
    return d;
  }
  return core::make_error("hid " + want + ": no such device (" + std::to_string(list->size()) +
                              " with these ids present)",
                          ENODEV);
}

}  // namespace

core::Result<std::unique_ptr<HidTransport>> HidTransport::open(HidBackend& backend, const HidSelector& selector,
                                                               const core::Clock& clock) {
  HidDeviceInfo info;
  if (!selector.path.empty()) {
    info.path = selector.path;
    if (auto list = backend.enumerate(0, 0)) {
      for (const auto& d : *list) {
        if (d.path == selector.path) info = d;
      }
    }
  } else {
    auto chosen = choose(backend, selector);
    if (!chosen) return chosen.error();
    info = chosen.value();
  }
  auto dev = backend.open_path(info.path);
  if (!dev) return core::make_error("hid:" + info.path + ": open: " + dev.error().message, dev.error().code);
  return std::unique_ptr<HidTransport>(new HidTransport(std::move(dev.value()), std::move(info), clock));
}

HidTransport::HidTransport(std::unique_ptr<HidDevice> device, HidDeviceInfo info, const core::Clock& clock)
    : device_(std::move(device)), info_(std::move(info)), name_("hid:" + info_.path), clock_(clock) {}

IoResult HidTransport::read_some(std::span<std::uint8_t> into, core::Nanos timeout_ns) {
  IoResult r;
  if (gone_) {
    r.status = IoStatus::gone;
    r.message = name_ + ": device gone";
    return r;
  }
  if (pending_offset_ < pending_.size()) {
    const std::size_t n = std::min(into.size(), pending_.size() - pending_offset_);
    std::copy_n(pending_.begin() + static_cast<std::ptrdiff_t>(pending_offset_), n, into.begin());
    pending_offset_ += n;
    r.bytes = n;
    r.host_ns = pending_host_ns_;
    return r;
  }
  pending_.resize(kMaxReportBytes);
  const int got = device_->read(pending_, timeout_ms(timeout_ns));
  if (got < 0) {
    gone_ = true;
    r.status = IoStatus::gone;
    r.error = EIO;
    r.message = name_ + ": hid_read_timeout: " + device_->last_error();
    pending_.clear();
    return r;
  }
  if (got == 0) {
    pending_.clear();
    r.status = IoStatus::timeout;
    return r;
  }
  pending_.resize(static_cast<std::size_t>(got));
  pending_host_ns_ = clock_.now_ns();
  pending_offset_ = 0;
  return read_some(into, 0);
}

IoResult HidTransport::write_all(std::span<const std::uint8_t> bytes) {
  IoResult r;
  if (gone_) {
    r.status = IoStatus::gone;
    r.message = name_ + ": device gone";
    return r;
  }
  if (bytes.empty()) return r;
  const int n = device_->write(bytes);
  if (n < 0) {
    r.status = IoStatus::error;
    r.error = EIO;
    r.message = name_ + ": hid_write: " + device_->last_error();
    return r;
  }
  if (static_cast<std::size_t>(n) < bytes.size()) {
    r.status = IoStatus::error;
    r.error = EIO;
    r.bytes = static_cast<std::size_t>(n);
    r.message = name_ + ": hid_write: short write (" + std::to_string(n) + " of " + std::to_string(bytes.size()) + ")";
    return r;
  }
  r.bytes = bytes.size();
  return r;
}

void HidTransport::discard_input() {
  pending_.clear();
  pending_offset_ = 0;
  if (gone_) return;
  std::vector<std::uint8_t> scratch(kMaxReportBytes);
  for (int i = 0; i < 256 && device_->read(scratch, 0) > 0; ++i) {
  }
}

}  // namespace graspd::drivers::transport
