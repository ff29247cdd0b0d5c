# Unit tests of the Gypsy exoskeleton codec, driver and emulator, and of graspctl's gypsy commands.
graspd_test(gypsy_unit_tests
  SOURCES codec_serial_test.cpp codec_can_test.cpp driver_test.cpp emulator_test.cpp sample_test.cpp
  DEPS graspd::gypsy graspd::transport)
graspd_test(gypsy_cli_tests SOURCES cli_test.cpp TIMEOUT 60)
add_dependencies(gypsy_cli_tests graspctl)
