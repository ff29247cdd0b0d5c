# core: shared types (time, geometry, results, samples, arm and hand models, kinematics). Depends on nothing.
configure_file(version.hpp.in ${PROJECT_BINARY_DIR}/core/version.hpp @ONLY)
file(GLOB GRASPD_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
graspd_library(core SOURCES ${GRASPD_CORE_SOURCES} PRIVATE_DEPS tomlplusplus::tomlplusplus)
