# Unit tests of drivers/transport: capture format, serial/pty, replay and replay peer, fake, hid/usb, CAN.
graspd_test(transport_test SOURCES can_test.cpp candump_test.cpp capture_test.cpp capture_writer_test.cpp
  fake_test.cpp hid_test.cpp replay_peer_test.cpp replay_test.cpp serial_config_test.cpp serial_pty_test.cpp
  tap_test.cpp usb_test.cpp
  DEPS graspd::transport Threads::Threads TIMEOUT 60)
