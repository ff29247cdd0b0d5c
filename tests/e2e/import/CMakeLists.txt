# End to end: `graspctl import` on the real dfki-pillow take (tests/fixtures/dfki-pillow) and on bad input.
graspd_test(import_e2e_tests SOURCES import_e2e_test.cpp DEPS graspd::matcher graspd::core TIMEOUT 120)
target_compile_definitions(import_e2e_tests PRIVATE GRASPCTL_PATH="$<TARGET_FILE:graspctl>")
add_dependencies(import_e2e_tests graspctl)
