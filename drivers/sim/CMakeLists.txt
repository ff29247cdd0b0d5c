# drivers/sim: the simulated subject (reach-and-grasp motion, hand and arm poses) driving both emulators on one
# clock, and its offline streams.
graspd_library(sim
  SOURCES arm_ik.cpp grasp_hand.cpp offline.cpp pose_input.cpp poses.cpp profiles.cpp reach.cpp rig.cpp session.cpp
          sources.cpp subject_gen.cpp
  DEPS graspd::core graspd::transport graspd::cyberglove graspd::gypsy)
