// USB device matching, enumeration and hotplug (native or by rescans) over the UsbBackend seam (see usb.hpp).
#include "drivers/transport/usb.hpp"

#include <cerrno>
#include <charconv>
#include <cstdio>
#include <set>
#include <thread>

namespace graspd::drivers::transport {
namespace {

std::string hex4(std::uint16_t v) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "%04x", v);
  return buf;
}

core::Result<std::optional<std::uint16_t>> parse_id(std::string_view tok, std::string_view text, const char* what) {
  if (tok == "*") return std::optional<std::uint16_t>{};
  unsigned v = 0;
  auto [p, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), v, 16);
  if (tok.empty() || tok.size() > 4 || ec != std::errc() || p != tok.data() + tok.size()) {
    return core::make_error("usb match '" + std::string(text) + "': " + what + " '" + std::string(tok) +
                                "' must be 1-4 hex digits or *",
                            EINVAL);
  }
  return std::optional<std::uint16_t>(static_cast<std::uint16_t>(v));
}

std::string describe_match(const UsbMatch& m) {
  std::string s = (m.vendor_id ? hex4(*m.vendor_id) : "*") + ":" + (m.product_id ? hex4(*m.product_id) : "*");
  if (m.serial_number) s += "/" + *m.serial_number;
  return s;
}

}  // namespace

std::string UsbDeviceInfo::key() const { return std::to_string(bus) + ":" + std::to_string(address); }

std::string UsbDeviceInfo::describe() const {
  std::string s = (port_path.empty() ? key() : port_path) + " " + hex4(vendor_id) + ":" + hex4(product_id);
  if (!serial_number.empty()) s += " serial " + serial_number;
  if (!manufacturer.empty() || !product.empty()) {
    s += " (" + manufacturer + (manufacturer.empty() || product.empty() ? "" : " ") + product + ")";
  }
  return s;
}

bool UsbMatch::matches(const UsbDeviceInfo& info) const {
  if (vendor_id && *vendor_id != info.vendor_id) return false;
  if (product_id && *product_id != info.product_id) return false;
  if (serial_number && *serial_number != info.serial_number) return false;
  return true;
}

core::Result<UsbMatch> UsbMatch::parse(std::string_view text) {
  const auto colon = text.find(':');
  if (colon == std::string_view::npos) {
    return core::make_error("usb match '" + std::string(text) + "': want VVVV:PPPP[/SERIAL]", EINVAL);
  }
  const auto slash = text.find('/', colon);
  UsbMatch m;
  auto vid = parse_id(text.substr(0, colon), text, "vendor id");
  if (!vid) return vid.error();
  const auto pid_tok = text.substr(colon + 1, slash == std::string_view::npos ? std::string_view::npos : slash - colon - 1);
  auto pid = parse_id(pid_tok, text, "product id");
  if (!pid) return pid.error();
  m.vendor_id = *vid;
  m.product_id = *pid;
  if (slash != std::string_view::npos) {
    if (slash + 1 >= text.size()) return core::make_error("usb match '" + std::string(text) + "': empty serial", EINVAL);
    m.serial_number = std::string(text.substr(slash + 1));
  }
  return m;
}

core::Result<std::vector<UsbDeviceInfo>> UsbEnumerator::find(const UsbMatch& match) {
  auto all = backend_.list_devices();
  if (!all) return all.error();
  std::vector<UsbDeviceInfo> out;
  for (auto& d : *all) {
    if (match.matches(d)) out.push_back(std::move(d));
  }
  return out;
}

core::Result<UsbDeviceInfo> UsbEnumerator::find_one(const UsbMatch& match) {
  auto found = find(match);
  if (!found) return core::make_error("usb " + describe_match(match) + ": " + found.error().message, found.error().code);
  if (found->empty()) return core::make_error("usb: no device " + describe_match(match), ENODEV);
  if (found->size() > 1) {
    std::string list;
    for (const auto& d : *found) list += (list.empty() ? "" : "; ") + d.describe();
    return core::make_error("usb " + describe_match(match) + ": " + std::to_string(found->size()) +
                                " devices match (give a serial number): " + list,
                            EEXIST);
  }
  return found->front();
}

UsbHotplug::UsbHotplug(UsbBackend& backend, UsbMatch match, UsbEventFn fn)
    : backend_(backend), match_(std::move(match)), fn_(std::move(fn)) {}

UsbHotplug::~UsbHotplug() { stop(); }

core::Status UsbHotplug::start(bool report_present) {
  if (started_) return core::ok_status();
  native_ = backend_.has_hotplug() && !force_rescan_;
  if (native_) {
    auto h = backend_.register_hotplug(match_, report_present, fn_);
    if (!h) return core::make_error("usb hotplug " + describe_match(match_) + ": " + h.error().message, h.error().code);
    handle_ = h.value();
  } else if (!report_present) {
    auto found = UsbEnumerator(backend_).find(match_);
    if (!found) return core::make_error("usb rescan " + describe_match(match_) + ": " + found.error().message,
                                        found.error().code);
    for (auto& d : *found) known_.emplace(d.key(), std::move(d));
  }
  started_ = true;
  return core::ok_status();
}

core::Status UsbHotplug::rescan() {
  auto found = UsbEnumerator(backend_).find(match_);
  if (!found) return core::make_error("usb rescan " + describe_match(match_) + ": " + found.error().message,
                                      found.error().code);
  std::map<std::string, UsbDeviceInfo> now;
  for (auto& d : *found) now.emplace(d.key(), std::move(d));
  // Departures first, so a device re-plugged at the same address between scans reads as left then arrived.
  std::vector<UsbDeviceInfo> left;
  std::vector<UsbDeviceInfo> arrived;
  for (const auto& [k, d] : known_) {
    auto it = now.find(k);
    if (it == now.end() || it->second.serial_number != d.serial_number) left.push_back(d);
  }
  for (const auto& [k, d] : now) {
    auto it = known_.find(k);
    if (it == known_.end() || it->second.serial_number != d.serial_number) arrived.push_back(d);
  }
  known_ = std::move(now);
  for (const auto& d : left) fn_(UsbEvent::left, d);
  for (const auto& d : arrived) fn_(UsbEvent::arrived, d);
  changed_ = !left.empty() || !arrived.empty();
  return core::ok_status();
}

core::Status UsbHotplug::poll(core::Nanos timeout_ns) {
  if (!started_) return core::make_error("usb hotplug " + describe_match(match_) + ": poll before start", EINVAL);
  if (native_) return backend_.handle_events(timeout_ns);
  if (auto st = rescan(); !st || changed_ || timeout_ns <= 0) return st;
  std::this_thread::sleep_for(std::chrono::nanoseconds(timeout_ns));
  return rescan();
}

void UsbHotplug::stop() {
  if (!started_) return;
  if (native_ && handle_ >= 0) backend_.deregister_hotplug(handle_);
  handle_ = -1;
  known_.clear();
  started_ = false;
}

}  // namespace graspd::drivers::transport
