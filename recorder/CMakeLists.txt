# recorder: sessions, clips, recovery, replay and export (README "Layout"). Depends on drivers (the codecs, for
# replaying a clip's raw bytes), fusion and protocol (docs/architecture.md).
file(GLOB GRASPD_RECORDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
graspd_library(recorder SOURCES ${GRASPD_RECORDER_SOURCES}
  DEPS graspd::core graspd::transport graspd::cyberglove graspd::gypsy graspd::fusion graspd::protocol fmt::fmt
       nlohmann_json::nlohmann_json)
