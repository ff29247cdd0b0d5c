# drivers/cyberglove: codec (pure), emulator (pure state machine + runner), driver.
graspd_library(cyberglove
  SOURCES codec.cpp device.cpp driver.cpp emulator.cpp encoder.cpp handshake.cpp motion.cpp record_json.cpp sample.cpp
          timecode.cpp
  DEPS graspd::core graspd::transport
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
