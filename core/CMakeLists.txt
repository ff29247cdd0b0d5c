# core: shared types (time, geometry, results, samples, arm and hand models, kinematics). Depends on nothing.
configure_file(version.hpp.in ${PROJECT_BINARY_DIR}/core/version.hpp @ONLY)
graspd_library(core SOURCES hand_model.cpp kinematics.cpp subject.cpp time.cpp PRIVATE_DEPS tomlplusplus::tomlplusplus)
