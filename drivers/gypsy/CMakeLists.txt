# drivers/gypsy: the exoskeleton's codec (pure), driver (serial + CAN) and emulator.
graspd_library(gypsy
  SOURCES channel_source.cpp codec.cpp device.cpp driver.cpp emulator.cpp links.cpp report.cpp sample.cpp silence_log.cpp
  DEPS graspd::core graspd::transport
  PRIVATE_DEPS spdlog::spdlog fmt::fmt nlohmann_json::nlohmann_json)
