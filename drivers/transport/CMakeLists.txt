# drivers/transport: serial (termios), pty, replay, fake, hidapi, libusb, SocketCAN, candump, capture files.
graspd_library(transport
  SOURCES can.cpp candump.cpp candump_io.cpp capture.cpp capture_writer.cpp fake.cpp fake_hid.cpp fake_usb.cpp
          fd_io.cpp hid.cpp hid_hidapi.cpp io_status.cpp pty.cpp recording_transport.cpp replay.cpp replay_peer.cpp
          replay_timing.cpp serial.cpp serial_config.cpp tap.cpp usb.cpp usb_libusb.cpp
  DEPS graspd::core
  PRIVATE_DEPS PkgConfig::LIBUSB PkgConfig::HIDAPI Threads::Threads)
