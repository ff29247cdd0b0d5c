# tests: unit/ mirrors the source tree; replay/ holds captures and expected outputs; e2e/ runs processes over
# ptys and loopback; fuzz/ holds libFuzzer targets (a clang build with -DGRASPD_FUZZ=ON).
if(GRASPD_TESTS)
  add_subdirectory(unit)
  add_subdirectory(replay)
  add_subdirectory(e2e)
  add_subdirectory(conformance)
endif()
add_subdirectory(fuzz)
