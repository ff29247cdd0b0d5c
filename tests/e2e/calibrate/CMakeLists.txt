# End to end: `graspctl calibrate --yes` against `graspctl emulate subject --poses` (scripted poses on stdin).
graspd_test(calibrate_e2e_tests SOURCES calibrate_test.cpp DEPS graspd::core TIMEOUT 90)
target_compile_definitions(calibrate_e2e_tests PRIVATE GRASPCTL_PATH="$<TARGET_FILE:graspctl>")
add_dependencies(calibrate_e2e_tests graspctl)
