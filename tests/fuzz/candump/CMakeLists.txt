# fuzz_candump: the candump log parser on arbitrary text; parse -> format -> parse must give the same entries.
# candump.cpp is compiled into the target so that it is instrumented.
graspd_fuzz_target(fuzz_candump SOURCES fuzz_candump.cpp ${PROJECT_SOURCE_DIR}/drivers/transport/candump.cpp
  DEPS graspd::core)
