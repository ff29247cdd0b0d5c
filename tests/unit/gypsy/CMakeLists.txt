# Unit tests of the Gypsy exoskeleton codec, driver and emulator.
graspd_test(gypsy_unit_tests
  SOURCES codec_serial_test.cpp codec_can_test.cpp driver_test.cpp emulator_test.cpp
  DEPS graspd::gypsy graspd::transport)
