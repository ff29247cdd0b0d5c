# libFuzzer target for the CyberGlove decoder in every mode (scripts/fuzz.sh builds and runs it). The codec is
# compiled into the target so that it is instrumented.
graspd_fuzz_target(fuzz_cyberglove SOURCES fuzz_cyberglove.cpp
  ${PROJECT_SOURCE_DIR}/drivers/cyberglove/codec.cpp ${PROJECT_SOURCE_DIR}/drivers/cyberglove/encoder.cpp
  DEPS graspd::core)
