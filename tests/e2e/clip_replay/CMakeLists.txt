# clip replay: the unit tests of recorder/clip_replay* (registered here until tests/unit/recorder/CMakeLists.txt
# picks up test_clip_replay*.cpp), and end to end: `graspctl sim dataset` clips replayed offline, written out as
# captures for `graspctl fuse`, and served on ptys to the real drivers.
if(TARGET graspd_recorder AND TARGET graspd_cyberglove AND TARGET graspd_gypsy AND TARGET graspd_fusion)
  file(GLOB CLIP_REPLAY_UNIT_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/unit/recorder/test_clip_replay*.cpp)
  graspd_test(clip_replay_tests SOURCES ${CLIP_REPLAY_UNIT_SOURCES}
    DEPS graspd::recorder graspd::cyberglove graspd::gypsy graspd::fusion graspd::transport graspd::core TIMEOUT 60)
endif()
if(TARGET graspctl AND TARGET graspd_recorder AND TARGET graspd_cyberglove AND TARGET graspd_gypsy)
  graspd_test(clip_replay_e2e_tests SOURCES clip_replay_e2e_test.cpp recorded_handshake_test.cpp
    DEPS graspd::recorder graspd::cyberglove graspd::gypsy graspd::transport graspd::core nlohmann_json::nlohmann_json
    TIMEOUT 90)
  target_compile_definitions(clip_replay_e2e_tests PRIVATE GRASPCTL_PATH="$<TARGET_FILE:graspctl>")
  add_dependencies(clip_replay_e2e_tests graspctl)
endif()
