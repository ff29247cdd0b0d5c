# Unit tests of the capture library (capture/): the sinks' bounded queues.
graspd_test(capture_unit_tests SOURCES sink_test.cpp DEPS graspd::capture TIMEOUT 30)
