# graspd end to end: simulated subject on ptys → device manager → fusion → matcher → subscribers over a Unix socket.
graspd_test(pipeline_e2e_tests
  SOURCES pipeline_e2e_test.cpp daemon_harness.cpp
  DEPS graspd::daemon graspd::sim graspd::fusion graspd::matcher graspd::cyberglove graspd::gypsy
       graspd::transport graspd::protocol graspd::core TIMEOUT 120)
add_dependencies(pipeline_e2e_tests graspctl)
# The device manager's raw tap (on_raw) on the simulated subject's ptys.
graspd_test(device_raw_e2e_tests
  SOURCES device_raw_test.cpp daemon_harness.cpp
  DEPS graspd::daemon graspd::sim graspd::fusion graspd::matcher graspd::cyberglove graspd::gypsy
       graspd::transport graspd::protocol graspd::core TIMEOUT 60)
