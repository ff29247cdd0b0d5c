// SerialPort: termios raw mode, poll() timeouts, and "gone" on a vanished device (see serial.hpp).
#include "drivers/transport/serial.hpp"

#include <fcntl.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "drivers/transport/fd_io.hpp"

namespace graspd::drivers::transport {
namespace {

struct BaudEntry {
  int baud;
  speed_t code;
};

constexpr BaudEntry kBauds[] = {
    {50, B50},           {75, B75},           {110, B110},         {134, B134},         {150, B150},
    {200, B200},         {300, B300},         {600, B600},         {1200, B1200},       {1800, B1800},
    {2400, B2400},       {4800, B4800},       {9600, B9600},       {19200, B19200},     {38400, B38400},
    {57600, B57600},     {115200, B115200},   {230400, B230400},   {460800, B460800},   {500000, B500000},
    {576000, B576000},   {921600, B921600},   {1000000, B1000000}, {1152000, B1152000}, {1500000, B1500000},
    {2000000, B2000000}, {2500000, B2500000}, {3000000, B3000000}, {3500000, B3500000}, {4000000, B4000000},
};

bool baud_code(int baud, speed_t& out) {
  for (const auto& e : kBauds) {
    if (e.baud == baud) {
      out = e.code;
      return true;
    }
  }
  return false;
}

core::Error sys_error(const std::string& who, const char* call, int e) {
  return core::make_error(who + ": " + call + ": " + std::strerror(e), e);
}

tcflag_t size_flag(int data_bits) {
  switch (data_bits) {
    case 5: return CS5;
    case 6: return CS6;
    case 7: return CS7;
    default: return CS8;
  }
}

}  // namespace

core::Status apply_serial_config(int fd, const SerialConfig& config, const std::string& who) {
  speed_t speed{};
  if (!baud_code(config.baud, speed)) {
    return core::make_error(who + ": baud " + std::to_string(config.baud) +
                                " is not a standard rate (50 … 4000000, e.g. 9600, 115200)",
                            EINVAL);
  }
  if (config.data_bits < 5 || config.data_bits > 8) {
    return core::make_error(who + ": data bits " + std::to_string(config.data_bits) + " must be 5..8", EINVAL);
  }
  if (config.stop_bits != 1 && config.stop_bits != 2) {
    return core::make_error(who + ": stop bits " + std::to_string(config.stop_bits) + " must be 1 or 2", EINVAL);
  }
  termios tio{};
  if (::tcgetattr(fd, &tio) != 0) return sys_error(who, "tcgetattr (not a serial port?)", errno);
  ::cfmakeraw(&tio);
  tio.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  tio.c_cflag &= ~static_cast<tcflag_t>(CSIZE | PARENB | PARODD | CSTOPB | CRTSCTS);
  tio.c_cflag |= size_flag(config.data_bits) | CLOCAL | CREAD;
  if (config.parity != Parity::none) tio.c_cflag |= PARENB;
  if (config.parity == Parity::odd) tio.c_cflag |= PARODD;
  if (config.stop_bits == 2) tio.c_cflag |= CSTOPB;
  if (config.flow == FlowControl::rtscts) tio.c_cflag |= CRTSCTS;
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  if (::cfsetispeed(&tio, speed) != 0 || ::cfsetospeed(&tio, speed) != 0) return sys_error(who, "cfsetspeed", errno);
  if (::tcsetattr(fd, TCSANOW, &tio) != 0) return sys_error(who, "tcsetattr", errno);
  termios check{};
  if (::tcgetattr(fd, &check) != 0) return sys_error(who, "tcgetattr", errno);
  if (::cfgetospeed(&check) != speed) {
    return core::make_error(who + ": tcsetattr: the driver did not accept baud " + std::to_string(config.baud),
                            EINVAL);
  }
  return core::ok_status();
}

core::Result<std::unique_ptr<SerialPort>> SerialPort::open(const std::string& path, const SerialConfig& config,
                                                           const core::Clock& clock) {
  if (!is_standard_baud(config.baud)) {
    return core::make_error(path + ": baud " + std::to_string(config.baud) +
                                " is not a standard rate (50 … 4000000, e.g. 9600, 115200)",
                            EINVAL);
  }
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return sys_error(path, "open", errno);
  if (auto st = apply_serial_config(fd, config, path); !st) {
    ::close(fd);
    return st.error();
  }
  (void)::ioctl(fd, TIOCEXCL);  // best effort: keep other programs off the port (undone in the destructor)
  return std::unique_ptr<SerialPort>(new SerialPort(path, fd, config, clock));
}

SerialPort::SerialPort(std::string path, int fd, SerialConfig config, const core::Clock& clock)
    : path_(std::move(path)), fd_(fd), config_(config), clock_(clock) {}

SerialPort::~SerialPort() {
  if (fd_ < 0) return;
  // The exclusive flag belongs to the tty, not the fd: on a pty whose slave the emulator keeps open it would
  // outlive us and make the driver's own re-open fail with EBUSY (for non-root users).
  (void)::ioctl(fd_, TIOCNXCL);
  ::close(fd_);
}

IoResult SerialPort::read_some(std::span<std::uint8_t> into, core::Nanos timeout_ns) {
  return fd_io::read_some(fd_, into, timeout_ns, clock_, path_);
}

IoResult SerialPort::write_all(std::span<const std::uint8_t> bytes) {
  return fd_io::write_all(fd_, bytes, write_timeout_ns_, path_);
}

void SerialPort::discard_input() { ::tcflush(fd_, TCIFLUSH); }

core::Status SerialPort::reconfigure(const SerialConfig& config) {
  if (auto st = apply_serial_config(fd_, config, path_); !st) return st;
  config_ = config;
  return core::ok_status();
}

}  // namespace graspd::drivers::transport
