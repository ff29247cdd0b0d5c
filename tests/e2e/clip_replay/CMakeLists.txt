# clip replay end to end (its unit tests are in tests/unit/recorder): `graspctl sim dataset` clips replayed
# offline, written out as captures for `graspctl fuse`, and served on ptys to the real drivers.
graspd_test(clip_replay_e2e_tests SOURCES clip_replay_e2e_test.cpp recorded_handshake_test.cpp recorded_wait_test.cpp
  DEPS graspd::recorder graspd::cyberglove graspd::gypsy graspd::transport graspd::core nlohmann_json::nlohmann_json
  TIMEOUT 90)
target_compile_definitions(clip_replay_e2e_tests PRIVATE GRASPCTL_PATH="$<TARGET_FILE:graspctl>")
add_dependencies(clip_replay_e2e_tests graspctl)
