# Unit tests of mqtt/: the [mqtt] configuration (read by daemon/config.cpp) and the publisher's bounded queue.
graspd_test(test_mqtt SOURCES test_mqtt_config.cpp test_drop_queue.cpp DEPS graspd::daemon graspd::mqtt TIMEOUT 30)
