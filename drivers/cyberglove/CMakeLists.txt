# drivers/cyberglove: codec (pure), emulator (pure state machine + runner), driver.
file(GLOB GRASPD_CYBERGLOVE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
graspd_library(cyberglove SOURCES ${GRASPD_CYBERGLOVE_SOURCES} DEPS graspd::core graspd::transport
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
