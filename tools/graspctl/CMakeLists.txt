# graspctl: one subcommand family per file (cmd_*.cpp); main.cpp wires them together.
file(GLOB GRASPCTL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
set(GRASPCTL_DEPS graspd::core graspd::transport graspd::cyberglove graspd::gypsy graspd::sim graspd::fusion
  graspd::matcher graspd::importers graspd::recorder graspd::protocol graspd::daemon CLI11::CLI11
  nlohmann_json::nlohmann_json spdlog::spdlog fmt::fmt)
graspd_executable(graspctl SOURCES ${GRASPCTL_SOURCES} DEPS ${GRASPCTL_DEPS})
install(TARGETS graspctl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
