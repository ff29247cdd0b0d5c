# daemon: graspd's library (config, server, sd_notify / socket activation) and the `graspd` executable.
set(GRASPD_DAEMON_SOURCES
  batch_send.cpp client.cpp client_session.cpp config.cpp config_files.cpp delivery_queue.cpp interfaces.cpp
  listeners.cpp pipeline_host.cpp server.cpp systemd_glue.cpp)
# The server's needs plus the capture pipeline it runs (capture/) and its MQTT publisher (mqtt/).
set(GRASPD_DAEMON_DEPS graspd::core graspd::protocol graspd::asio spdlog::spdlog fmt::fmt graspd::capture graspd::mqtt)
graspd_library(daemon SOURCES ${GRASPD_DAEMON_SOURCES} DEPS ${GRASPD_DAEMON_DEPS}
  PRIVATE_DEPS tomlplusplus::tomlplusplus PkgConfig::LIBURING)

graspd_executable(graspd SOURCES main.cpp DEPS graspd::daemon CLI11::CLI11)
set(GRASPD_CONFIG_DIR "/etc/graspd" CACHE PATH "Where graspd.toml.example is installed (graspd reads graspd.toml there)")
install(TARGETS graspd RUNTIME DESTINATION ${CMAKE_INSTALL_SBINDIR} COMPONENT daemon)
install(FILES graspd.toml.example DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples COMPONENT daemon)
install(FILES graspd.toml.example DESTINATION ${GRASPD_CONFIG_DIR} COMPONENT daemon)
