// The real UsbBackend on libusb-1.0: device list with descriptors, and native hotplug whose callbacks are
// queued and delivered from handle_events (libusb forbids most calls, e.g. opening, inside a hotplug callback).
#include <libusb-1.0/libusb.h>

#include <cerrno>
#include <memory>

#include "drivers/transport/usb.hpp"

namespace graspd::drivers::transport {
namespace {

std::string usb_error(const char* call, int rc) {
  return std::string(call) + ": " + libusb_error_name(rc) + " (" + libusb_strerror(static_cast<libusb_error>(rc)) + ")";
}

std::string read_string(libusb_device_handle* h, std::uint8_t index) {
  if (!h || index == 0) return {};
  unsigned char buf[256];
  const int n = libusb_get_string_descriptor_ascii(h, index, buf, sizeof buf);
  return n > 0 ? std::string(reinterpret_cast<char*>(buf), static_cast<std::size_t>(n)) : std::string();
}

UsbDeviceInfo describe(libusb_device* dev, bool read_strings) {
  UsbDeviceInfo i;
  i.bus = libusb_get_bus_number(dev);
  i.address = libusb_get_device_address(dev);
  std::uint8_t ports[8];
  const int np = libusb_get_port_numbers(dev, ports, sizeof ports);
  i.port_path = std::to_string(i.bus);
  for (int k = 0; k < np; ++k) i.port_path += (k == 0 ? "-" : ".") + std::to_string(ports[k]);
  libusb_device_descriptor d{};
  if (libusb_get_device_descriptor(dev, &d) == 0) {
    i.vendor_id = d.idVendor;
    i.product_id = d.idProduct;
    i.bcd_device = d.bcdDevice;
    i.device_class = d.bDeviceClass;
    i.num_configurations = d.bNumConfigurations;
    libusb_device_handle* h = nullptr;
    if (read_strings && libusb_open(dev, &h) == 0) {
      i.manufacturer = read_string(h, d.iManufacturer);
      i.product = read_string(h, d.iProduct);
      i.serial_number = read_string(h, d.iSerialNumber);
      libusb_close(h);
    }
  }
  return i;
}

class LibusbBackend final : public UsbBackend {
 public:
  explicit LibusbBackend(libusb_context* ctx) : ctx_(ctx) {}
  ~LibusbBackend() override {
    for (auto& [id, reg] : regs_) libusb_hotplug_deregister_callback(ctx_, reg->handle);
    for (auto& p : pending_) libusb_unref_device(p.dev);
    libusb_exit(ctx_);
  }

  core::Result<std::vector<UsbDeviceInfo>> list_devices() override {
    libusb_device** list = nullptr;
    const ssize_t n = libusb_get_device_list(ctx_, &list);
    if (n < 0) return core::make_error(usb_error("libusb_get_device_list", static_cast<int>(n)), EIO);
    std::vector<UsbDeviceInfo> out;
    for (ssize_t k = 0; k < n; ++k) {
      out.push_back(describe(list[k], true));
      cache_[out.back().key()] = out.back();
    }
    libusb_free_device_list(list, 1);
    return out;
  }

  bool has_hotplug() const override { return libusb_has_capability(LIBUSB_CAP_HAS_HOTPLUG) != 0; }

  core::Result<int> register_hotplug(const UsbMatch& match, bool enumerate_present, UsbEventFn fn) override {
    auto reg = std::make_unique<Registration>();
    reg->self = this;
    reg->id = next_id_++;
    reg->match = match;
    reg->fn = std::move(fn);
    const int rc = libusb_hotplug_register_callback(
        ctx_,
        static_cast<libusb_hotplug_event>(LIBUSB_HOTPLUG_EVENT_DEVICE_ARRIVED | LIBUSB_HOTPLUG_EVENT_DEVICE_LEFT),
        enumerate_present ? LIBUSB_HOTPLUG_ENUMERATE : static_cast<libusb_hotplug_flag>(0),
        match.vendor_id ? *match.vendor_id : LIBUSB_HOTPLUG_MATCH_ANY,
        match.product_id ? *match.product_id : LIBUSB_HOTPLUG_MATCH_ANY, LIBUSB_HOTPLUG_MATCH_ANY, &on_event,
        reg.get(), &reg->handle);
    if (rc != LIBUSB_SUCCESS) return core::make_error(usb_error("libusb_hotplug_register_callback", rc), EIO);
    const int id = reg->id;
    regs_.emplace(id, std::move(reg));
    return id;
  }

  void deregister_hotplug(int handle) override {
    auto it = regs_.find(handle);
    if (it == regs_.end()) return;
    libusb_hotplug_deregister_callback(ctx_, it->second->handle);
    std::erase_if(pending_, [&](const Pending& p) {
      if (p.reg != handle) return false;
      libusb_unref_device(p.dev);
      return true;
    });
    regs_.erase(it);
  }

  core::Status handle_events(core::Nanos timeout_ns) override {
    timeval tv{};
    const core::Nanos t = timeout_ns < 0 ? 0 : timeout_ns;
    tv.tv_sec = static_cast<time_t>(t / core::kNsPerSec);
    tv.tv_usec = static_cast<suseconds_t>((t % core::kNsPerSec) / core::kNsPerUs);
    const int rc = libusb_handle_events_timeout_completed(ctx_, &tv, nullptr);
    if (rc != LIBUSB_SUCCESS && rc != LIBUSB_ERROR_INTERRUPTED && rc != LIBUSB_ERROR_TIMEOUT) {
      return core::make_error(usb_error("libusb_handle_events_timeout_completed", rc), EIO);
    }
    deliver();
    return core::ok_status();
  }

 private:
  struct Registration {
    LibusbBackend* self = nullptr;
    int id = 0;
    UsbMatch match;
    UsbEventFn fn;
    libusb_hotplug_callback_handle handle{};
  };
  struct Pending {
    int reg;
    UsbEvent event;
    libusb_device* dev;
  };

  static int LIBUSB_CALL on_event(libusb_context*, libusb_device* dev, libusb_hotplug_event event, void* user) {
    auto* reg = static_cast<Registration*>(user);
    const UsbEvent e = event == LIBUSB_HOTPLUG_EVENT_DEVICE_ARRIVED ? UsbEvent::arrived : UsbEvent::left;
    reg->self->pending_.push_back(Pending{reg->id, e, libusb_ref_device(dev)});
    return 0;  // stay registered
  }

  void deliver() {
    std::vector<Pending> batch;
    batch.swap(pending_);
    for (const Pending& p : batch) {
      UsbDeviceInfo info = describe(p.dev, p.event == UsbEvent::arrived);
      if (p.event == UsbEvent::left) {
        if (auto c = cache_.find(info.key()); c != cache_.end()) info = c->second;
        cache_.erase(info.key());
      } else {
        cache_[info.key()] = info;
      }
      libusb_unref_device(p.dev);
      auto it = regs_.find(p.reg);
      if (it != regs_.end() && it->second->match.matches(info)) it->second->fn(p.event, info);
    }
  }

  libusb_context* ctx_;
  int next_id_ = 1;
  std::map<int, std::unique_ptr<Registration>> regs_;
  std::vector<Pending> pending_;
  std::map<std::string, UsbDeviceInfo> cache_;  // key → info, so a departure still has its serial number
};

}  // namespace

core::Result<std::unique_ptr<UsbBackend>> make_libusb_backend() {
  libusb_context* ctx = nullptr;
  const int rc = libusb_init(&ctx);
  if (rc != LIBUSB_SUCCESS) return core::make_error(usb_error("libusb_init", rc), EIO);
  return std::unique_ptr<UsbBackend>(std::make_unique<LibusbBackend>(ctx));
}

}  // namespace graspd::drivers::transport
