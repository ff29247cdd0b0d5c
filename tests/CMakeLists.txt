# tests: unit/ mirrors the source tree; replay/ holds captures and expected outputs; e2e/ runs processes over
# ptys and loopback; conformance/ checks graspctl's public contracts; fuzz/ holds libFuzzer targets (a clang
# build with -DGRASPD_FUZZ=ON).
if(GRASPD_TESTS)
  add_subdirectory(unit)
  add_subdirectory(replay)
  add_subdirectory(e2e)
  add_subdirectory(conformance)
  graspd_check_test_sources(${CMAKE_CURRENT_SOURCE_DIR}/unit ${CMAKE_CURRENT_SOURCE_DIR}/replay
                            ${CMAKE_CURRENT_SOURCE_DIR}/e2e)
endif()
add_subdirectory(fuzz)
