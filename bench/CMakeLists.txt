# Benchmarks: never part of the test run. One bench_<area>.cpp per area; see bench/RESULTS.md.
file(GLOB GRASPD_BENCHES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${GRASPD_BENCHES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_compile_options(${name} PRIVATE ${GRASPD_WARNINGS})
  target_link_libraries(${name} PRIVATE benchmark::benchmark)
  foreach(lib core transport cyberglove gypsy sim fusion matcher recorder protocol)
    if(TARGET graspd_${lib})
      target_link_libraries(${name} PRIVATE graspd::${lib})
    endif()
  endforeach()
  if(name MATCHES "^bench_daemon" AND TARGET graspd_daemon)  # daemon benchmarks need the daemon library
    target_link_libraries(${name} PRIVATE graspd::daemon)
  endif()
endforeach()
add_subdirectory(reader) # the load tools' batched socket reads
add_subdirectory(load)   # the whole-daemon load tool
add_subdirectory(floor)  # the same path with no daemon work: its latency floor
