# CyberGlove replay regression suite: captures (*.cap) replayed through the real driver over a pty, and decoded
# offline by graspctl, each diffed against its expected output (*.cap.chk, *.cap.decode.chk). See ../README.md.
graspd_executable(cyberglove_fixture_writer SOURCES fixture_writer.cpp DEPS graspd::cyberglove graspd::transport)
graspd_test(cyberglove_replay_tests SOURCES replay_test.cpp DEPS graspd::cyberglove graspd::transport
  Threads::Threads TIMEOUT 120 LABELS replay)
add_dependencies(cyberglove_replay_tests graspctl)
