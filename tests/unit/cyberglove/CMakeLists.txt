# Unit tests of the CyberGlove codec, emulator and driver (drivers/cyberglove).
graspd_test(cyberglove_tests SOURCES codec_test.cpp driver_test.cpp emulator_test.cpp sample_test.cpp timecode_test.cpp
  DEPS graspd::cyberglove graspd::transport graspd::fusion TIMEOUT 60)
