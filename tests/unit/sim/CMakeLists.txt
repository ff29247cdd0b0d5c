# Unit tests of the simulated subject (drivers/sim): profiles, IK, the reach-and-grasp generator.
graspd_test(sim_unit_tests
  SOURCES profiles_test.cpp arm_ik_test.cpp reach_test.cpp session_test.cpp offline_test.cpp poses_test.cpp
  DEPS graspd::sim graspd::fusion graspd::cyberglove graspd::gypsy graspd::core)
