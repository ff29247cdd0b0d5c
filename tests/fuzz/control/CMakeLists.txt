# fuzz_control: graspd's request handling over whole ClientMessages built from the fuzzer's bytes (structured: each
# field chosen and filled from the input, the file-naming ones from a palette of /dev/zero, a FIFO, a directory, a
# symlink, huge and NUL-laden strings). request_limits.cpp and request_files.cpp are compiled into the target so that
# they are instrumented.
graspd_fuzz_target(fuzz_control SOURCES fuzz_control.cpp ${PROJECT_SOURCE_DIR}/capture/request_limits.cpp
  ${PROJECT_SOURCE_DIR}/capture/request_files.cpp DEPS graspd::daemon)
target_compile_definitions(fuzz_control PRIVATE GRASPD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
