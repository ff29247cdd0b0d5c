# Guided recording sessions end to end (their unit tests are in tests/unit/recorder): graspctl emulate (ptys) → graspctl session start|resume driven by piped commands. Real time and
# kill -9 bounds: SERIAL.
graspd_test(session_e2e_tests SOURCES session_cli_test.cpp
  DEPS graspd::recorder graspd::cyberglove graspd::transport TIMEOUT 120 SERIAL)
target_compile_definitions(session_e2e_tests PRIVATE GRASPCTL_PATH="$<TARGET_FILE:graspctl>")
add_dependencies(session_e2e_tests graspctl)
