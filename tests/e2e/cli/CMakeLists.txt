# graspctl's exit codes and messages when the lab gets something wrong: a port that never opens, a bad option.
graspd_test(cli_e2e_tests SOURCES cli_errors_test.cpp DEPS graspd::core TIMEOUT 60)
target_compile_definitions(cli_e2e_tests PRIVATE GRASPCTL_PATH="$<TARGET_FILE:graspctl>")
add_dependencies(cli_e2e_tests graspctl)
