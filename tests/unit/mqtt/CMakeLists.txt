# Unit tests of mqtt/: the [mqtt] configuration (read by daemon/config.cpp).
graspd_test(test_mqtt SOURCES test_mqtt_config.cpp DEPS graspd::daemon graspd::mqtt TIMEOUT 30)
