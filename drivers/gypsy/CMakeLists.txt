# drivers/gypsy: the exoskeleton's codec (pure), driver (serial + CAN) and emulator.
file(GLOB GRASPD_GYPSY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
graspd_library(gypsy SOURCES ${GRASPD_GYPSY_SOURCES} DEPS graspd::core graspd::transport
  PRIVATE_DEPS spdlog::spdlog fmt::fmt nlohmann_json::nlohmann_json)
