# daemon: see README "Layout".
file(GLOB GRASPD_DAEMON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(GRASPD_DAEMON_SOURCES)
  graspd_library(daemon SOURCES ${GRASPD_DAEMON_SOURCES} DEPS graspd::core graspd::protocol graspd::transport graspd::fusion graspd::matcher graspd::recorder graspd::asio spdlog::spdlog)
endif()
