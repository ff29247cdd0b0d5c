# fuzz_framing: the client protocol's FrameDecoder and graspd.v1.ClientMessage parsing (the server's attack
# surface), fed in fuzzer-chosen pieces. framing.cpp is compiled into the target so that it is instrumented.
graspd_fuzz_target(fuzz_framing SOURCES fuzz_framing.cpp ${PROJECT_SOURCE_DIR}/protocol/framing.cpp
  DEPS graspd::protocol)
