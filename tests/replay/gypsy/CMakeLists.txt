# Gypsy replay regression: captures in cases/ (written by gypsy_fixture_writer) replayed through the real driver
# and diffed against cases/*.expected. Rebuild: see README.md.
add_executable(gypsy_fixture_writer fixture_writer.cpp)
target_compile_options(gypsy_fixture_writer PRIVATE ${GRASPD_WARNINGS})
target_link_libraries(gypsy_fixture_writer PRIVATE graspd::gypsy graspd::cyberglove graspd::transport)
graspd_test(gypsy_replay_tests SOURCES replay_test.cpp
  DEPS graspd::gypsy graspd::cyberglove graspd::transport Threads::Threads TIMEOUT 60)
# graspctl fuse on the pair with the exoskeleton half as a candump log: one timeline (fusion/timeline.hpp).
graspd_test(fuse_timeline_tests SOURCES fuse_timeline_test.cpp DEPS graspd::gypsy graspd::transport TIMEOUT 60)
target_compile_definitions(fuse_timeline_tests PRIVATE GRASPCTL_PATH="$<TARGET_FILE:graspctl>")
add_dependencies(fuse_timeline_tests graspctl)
