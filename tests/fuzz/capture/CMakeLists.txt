# fuzz_capture: parse_capture on arbitrary text; parse -> format -> parse must give the same capture. capture.cpp
# is compiled into the target so that libFuzzer's coverage instrumentation sees the parser.
graspd_fuzz_target(fuzz_capture SOURCES fuzz_capture.cpp ${PROJECT_SOURCE_DIR}/drivers/transport/capture.cpp
  DEPS graspd::core)
