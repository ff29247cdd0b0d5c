# Unit tests for core/: subject file, arm kinematics (synthetic and CMU BVH motion), hand model.
graspd_test(test_core_subject SOURCES subject_test.cpp DEPS graspd::core)
graspd_test(test_core_kinematics SOURCES kinematics_test.cpp bvh_reader.cpp DEPS graspd::core)
graspd_test(test_core_hand_model SOURCES hand_model_test.cpp DEPS graspd::core)
