# Guided recording sessions. The recorder's session unit tests live in tests/unit/recorder/test_session*.cpp and
# test_motion*.cpp; that folder's CMakeLists lists its sources by name, so they are registered here until it
# globs them (then this block steps aside). The end-to-end tests drive `graspctl session` over ptys.
if(TARGET graspd_recorder)
  file(READ ${PROJECT_SOURCE_DIR}/tests/unit/recorder/CMakeLists.txt _graspd_unit_recorder)
  if(NOT _graspd_unit_recorder MATCHES "test_session|test_\\*")
    graspd_test(recorder_session_tests
      SOURCES ${PROJECT_SOURCE_DIR}/tests/unit/recorder/test_session.cpp
              ${PROJECT_SOURCE_DIR}/tests/unit/recorder/test_session_faults.cpp
              ${PROJECT_SOURCE_DIR}/tests/unit/recorder/test_motion_trigger.cpp
              ${PROJECT_SOURCE_DIR}/tests/unit/recorder/clip_fixtures.cpp
      DEPS graspd::recorder TIMEOUT 60)
  endif()
endif()
# End to end: graspctl emulate (ptys) → graspctl session start|resume driven by piped commands. Real time and
# kill -9 bounds: SERIAL.
if(TARGET graspctl AND TARGET graspd_recorder)
  graspd_test(session_e2e_tests SOURCES session_cli_test.cpp DEPS graspd::recorder TIMEOUT 120 SERIAL)
  target_compile_definitions(session_e2e_tests PRIVATE GRASPCTL_PATH="$<TARGET_FILE:graspctl>")
  add_dependencies(session_e2e_tests graspctl)
endif()
