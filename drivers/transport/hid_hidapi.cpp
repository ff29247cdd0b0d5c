// The real HidBackend on hidapi-hidraw.
#include <hidapi/hidapi.h>

#include <cerrno>
#include <cwchar>
#include <mutex>

#include "drivers/transport/hid.hpp"

namespace graspd::drivers::transport {
namespace {

// hidapi strings are wchar_t (UTF-32 on Linux); the lab's devices use ASCII, but encode everything as UTF-8.
std::string utf8(const wchar_t* w) {
  std::string out;
  if (!w) return out;
  for (; *w; ++w) {
    const auto c = static_cast<std::uint32_t>(*w);
    if (c < 0x80) {
      out += static_cast<char>(c);
    } else if (c < 0x800) {
      out += static_cast<char>(0xC0 | (c >> 6));
      out += static_cast<char>(0x80 | (c & 0x3F));
    } else if (c < 0x10000) {
      out += static_cast<char>(0xE0 | (c >> 12));
      out += static_cast<char>(0x80 | ((c >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (c & 0x3F));
    } else {
      out += static_cast<char>(0xF0 | (c >> 18));
      out += static_cast<char>(0x80 | ((c >> 12) & 0x3F));
      out += static_cast<char>(0x80 | ((c >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (c & 0x3F));
    }
  }
  return out;
}

std::string global_error() {
  const wchar_t* e = hid_error(nullptr);
  return e ? utf8(e) : std::string("unknown hidapi error");
}

class HidapiDevice final : public HidDevice {
 public:
  explicit HidapiDevice(hid_device* dev) : dev_(dev) {}
  ~HidapiDevice() override { hid_close(dev_); }
  int read(std::span<std::uint8_t> into, int timeout_ms) override {
    return hid_read_timeout(dev_, into.data(), into.size(), timeout_ms);
  }
  int write(std::span<const std::uint8_t> report) override { return hid_write(dev_, report.data(), report.size()); }
  std::string last_error() override {
    const wchar_t* e = hid_error(dev_);
    return e ? utf8(e) : std::string("unknown hidapi error");
  }

 private:
  hid_device* dev_;
};

class HidapiBackend final : public HidBackend {
 public:
  core::Result<std::vector<HidDeviceInfo>> enumerate(std::uint16_t vendor_id, std::uint16_t product_id) override {
    if (auto st = init(); !st) return st.error();
    std::vector<HidDeviceInfo> out;
    hid_device_info* list = hid_enumerate(vendor_id, product_id);
    for (hid_device_info* d = list; d; d = d->next) {
      HidDeviceInfo i;
      i.path = d->path ? d->path : "";
      i.vendor_id = d->vendor_id;
      i.product_id = d->product_id;
      i.serial_number = utf8(d->serial_number);
      i.manufacturer = utf8(d->manufacturer_string);
      i.product = utf8(d->product_string);
      i.interface_number = d->interface_number;
      i.usage_page = d->usage_page;
      i.usage = d->usage;
      out.push_back(std::move(i));
    }
    hid_free_enumeration(list);
    return out;
  }

  core::Result<std::unique_ptr<HidDevice>> open_path(const std::string& path) override {
    if (auto st = init(); !st) return st.error();
    hid_device* dev = hid_open_path(path.c_str());
    if (!dev) return core::make_error("hid_open_path: " + global_error(), ENODEV);
    return std::unique_ptr<HidDevice>(std::make_unique<HidapiDevice>(dev));
  }

 private:
  core::Status init() {
    std::call_once(once_, [this] { init_rc_ = hid_init(); });
    if (init_rc_ != 0) return core::make_error("hid_init: " + global_error(), EIO);
    return core::ok_status();
  }
  std::once_flag once_;
  int init_rc_ = 0;
};

}  // namespace

HidBackend& hidapi_backend() {
  static HidapiBackend backend;
  return backend;
}

}  // namespace graspd::drivers::transport
