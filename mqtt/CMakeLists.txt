# mqtt: graspd's publisher to an MQTT broker (docs/mqtt.md), over Debian's libmosquitto (libmosquitto-dev).
pkg_check_modules(LIBMOSQUITTO REQUIRED IMPORTED_TARGET GLOBAL libmosquitto)  # GLOBAL: the tests link it too
graspd_library(mqtt SOURCES publisher.cpp
  DEPS graspd::core graspd::protocol graspd::capture
  PRIVATE_DEPS PkgConfig::LIBMOSQUITTO spdlog::spdlog fmt::fmt)
