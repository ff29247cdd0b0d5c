# libFuzzer target for the Gypsy codec (serial decoder and CAN reassembler). The codec source is compiled into the
# target itself so that libFuzzer's coverage instrumentation sees it.
graspd_fuzz_target(fuzz_gypsy SOURCES fuzz_gypsy.cpp ${PROJECT_SOURCE_DIR}/drivers/gypsy/codec.cpp DEPS graspd::core)
