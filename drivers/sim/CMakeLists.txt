# drivers/sim
file(GLOB GRASPD_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
graspd_library(sim SOURCES ${GRASPD_SIM_SOURCES} DEPS graspd::core graspd::transport graspd::cyberglove graspd::gypsy)
