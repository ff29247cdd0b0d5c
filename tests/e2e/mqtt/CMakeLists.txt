# graspd's MQTT publisher against Debian's mosquitto broker, which the tests start on a free 127.0.0.1 port with a
# generated configuration; graspd runs as its own process on the simulated subject's ptys.
find_program(GRASPD_MOSQUITTO_EXE mosquitto PATHS /usr/sbin REQUIRED)
graspd_test(mqtt_e2e_tests
  SOURCES mqtt_e2e_test.cpp mqtt_harness.cpp ../pipeline/daemon_harness.cpp
  DEPS graspd::daemon graspd::sim graspd::fusion graspd::matcher graspd::cyberglove graspd::gypsy
       graspd::transport graspd::protocol graspd::core PkgConfig::LIBMOSQUITTO TIMEOUT 90)
add_dependencies(mqtt_e2e_tests graspd graspctl)
target_include_directories(mqtt_e2e_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/e2e/pipeline)
target_compile_definitions(mqtt_e2e_tests PRIVATE GRASPD_MOSQUITTO_EXE="${GRASPD_MOSQUITTO_EXE}")
