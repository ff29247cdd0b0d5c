# Unit tests of the daemon's pipeline parts: device lookup, control requests, the queries the pipeline asks.
graspd_test(pipeline_unit_tests
  SOURCES pipeline_test.cpp pipeline_order_test.cpp
  DEPS graspd::daemon graspd::fusion graspd::matcher graspd::cyberglove graspd::gypsy graspd::transport
       graspd::protocol graspd::core TIMEOUT 30)
