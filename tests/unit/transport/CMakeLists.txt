# Unit tests of drivers/transport: capture format, serial/pty, replay and replay peer, fake, hid/usb, CAN.
file(GLOB GRASPD_TRANSPORT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
graspd_test(transport_test SOURCES ${GRASPD_TRANSPORT_TEST_SOURCES} DEPS graspd::transport Threads::Threads
            TIMEOUT 60)
