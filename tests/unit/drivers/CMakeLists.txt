# Driver behaviour across the device drivers: the Gypsy's silence log, and the drivers' error texts.
graspd_test(test_drivers_logging SOURCES test_gypsy_silence_log.cpp test_driver_error_texts.cpp
  DEPS graspd::gypsy graspd::cyberglove graspd::transport spdlog::spdlog TIMEOUT 60)
# The Unix listener's group line (daemon/listeners.cpp). Its test sits with the daemon's tests; it is registered
# here because tests/unit/daemon/CMakeLists.txt belongs to another part (the line can move there as it is).
graspd_test(test_daemon_listeners SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/../daemon/test_listeners.cpp
  DEPS graspd::daemon spdlog::spdlog TIMEOUT 30)
