# daemon: graspd's library (config, server, sd_notify / socket activation) and the `graspd` executable.
file(GLOB GRASPD_DAEMON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER GRASPD_DAEMON_SOURCES EXCLUDE REGEX "/main\\.cpp$")
# The server's needs plus the capture pipeline it runs (capture/).
set(GRASPD_DAEMON_DEPS graspd::core graspd::protocol graspd::asio spdlog::spdlog fmt::fmt graspd::capture)
graspd_library(daemon SOURCES ${GRASPD_DAEMON_SOURCES} DEPS ${GRASPD_DAEMON_DEPS}
  PRIVATE_DEPS tomlplusplus::tomlplusplus PkgConfig::LIBURING)

graspd_executable(graspd SOURCES main.cpp DEPS graspd::daemon CLI11::CLI11)
set(GRASPD_CONFIG_DIR "/etc/graspd" CACHE PATH "Where graspd.toml.example is installed (graspd reads graspd.toml there)")
install(TARGETS graspd RUNTIME DESTINATION ${CMAKE_INSTALL_SBINDIR} COMPONENT daemon)
install(FILES graspd.toml.example DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples COMPONENT daemon)
install(FILES graspd.toml.example DESTINATION ${GRASPD_CONFIG_DIR} COMPONENT daemon)
