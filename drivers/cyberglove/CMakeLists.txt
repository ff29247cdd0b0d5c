# drivers/cyberglove
file(GLOB GRASPD_CYBERGLOVE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(GRASPD_CYBERGLOVE_SOURCES)
  graspd_library(cyberglove SOURCES ${GRASPD_CYBERGLOVE_SOURCES} DEPS graspd::core graspd::transport)
endif()
