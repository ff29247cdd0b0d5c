# drivers/transport: serial (termios), pty, replay, fake, hidapi, libusb, SocketCAN, candump, capture files.
file(GLOB GRASPD_TRANSPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
graspd_library(transport SOURCES ${GRASPD_TRANSPORT_SOURCES}
  DEPS graspd::core
  PRIVATE_DEPS PkgConfig::LIBUSB PkgConfig::HIDAPI Threads::Threads)
