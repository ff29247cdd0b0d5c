# recorder: sessions, clips, recovery, replay and export (README "Layout"). Depends on drivers (the codecs, for
# replaying a clip's raw bytes), fusion and protocol, as DESIGN.md's DAG says.
file(GLOB GRASPD_RECORDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(GRASPD_RECORDER_SOURCES)
  set(GRASPD_RECORDER_DEPS graspd::core fmt::fmt nlohmann_json::nlohmann_json)
  foreach(lib transport cyberglove gypsy fusion protocol)
    if(TARGET graspd_${lib})
      list(APPEND GRASPD_RECORDER_DEPS graspd::${lib})
    endif()
  endforeach()
  graspd_library(recorder SOURCES ${GRASPD_RECORDER_SOURCES} DEPS ${GRASPD_RECORDER_DEPS})
endif()
