# recorder: see README "Layout".
file(GLOB GRASPD_RECORDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(GRASPD_RECORDER_SOURCES)
  graspd_library(recorder SOURCES ${GRASPD_RECORDER_SOURCES} DEPS graspd::core graspd::transport graspd::fusion graspd::protocol)
endif()
