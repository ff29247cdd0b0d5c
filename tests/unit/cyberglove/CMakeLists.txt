# Unit tests of the CyberGlove codec, emulator and driver (drivers/cyberglove).
if(TARGET graspd_cyberglove)
  file(GLOB GRASPD_CYBERGLOVE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
  graspd_test(cyberglove_tests SOURCES ${GRASPD_CYBERGLOVE_TESTS} DEPS graspd::cyberglove graspd::transport
    graspd::fusion TIMEOUT 60)
endif()
