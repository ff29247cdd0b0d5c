# End to end over ptys: simulated subject → both emulators → the real drivers → clocks → fusion, vs ground truth.
graspd_test(sim_e2e_tests
  SOURCES sim_pipeline_test.cpp
  DEPS graspd::sim graspd::fusion graspd::cyberglove graspd::gypsy graspd::transport graspd::core TIMEOUT 90 SERIAL)
graspd_test(sim_graspctl_tests SOURCES graspctl_sim_test.cpp DEPS graspd::sim graspd::core nlohmann_json::nlohmann_json
  TIMEOUT 60)
target_compile_definitions(sim_graspctl_tests PRIVATE GRASPCTL_PATH="$<TARGET_FILE:graspctl>")
add_dependencies(sim_graspctl_tests graspctl)
graspd_test(sim_fuse_can_tests SOURCES graspctl_fuse_can_test.cpp DEPS graspd::core TIMEOUT 60)
target_compile_definitions(sim_fuse_can_tests PRIVATE GRASPCTL_PATH="$<TARGET_FILE:graspctl>")
add_dependencies(sim_fuse_can_tests graspctl)
