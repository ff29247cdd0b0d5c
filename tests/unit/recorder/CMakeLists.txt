# Recorder unit tests: container, CRC32C, writer faults (injected and on a real 1 MiB tmpfs), recovery, manifest,
# sessions (plan, takes, device loss, disk full, resume), the motion trigger, and clip replay through the codecs.
if(TARGET graspd_recorder)
  file(GLOB GRASPD_RECORDER_TEST_SOURCES CONFIGURE_DEPENDS
       ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
  graspd_test(recorder_tests SOURCES ${GRASPD_RECORDER_TEST_SOURCES} clip_fixtures.cpp replay_fixtures.cpp session_fixtures.cpp
    DEPS graspd::recorder graspd::cyberglove graspd::gypsy graspd::fusion graspd::transport graspd::core
    TIMEOUT 60)
endif()
