# matcher: see README "Layout".
file(GLOB GRASPD_MATCHER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
graspd_library(matcher SOURCES ${GRASPD_MATCHER_SOURCES} DEPS graspd::core PkgConfig::NANOFLANN nlohmann_json::nlohmann_json)
