# Benchmarks: never part of the test run. One bench_<area>.cpp per area; see bench/RESULTS.md.
foreach(name bench_cyberglove bench_fusion bench_gypsy bench_matcher bench_recorder)
  add_executable(${name} ${name}.cpp)
  target_compile_options(${name} PRIVATE ${GRASPD_WARNINGS})
  target_link_libraries(${name} PRIVATE benchmark::benchmark)
  foreach(lib core transport cyberglove gypsy sim fusion matcher recorder protocol)
    target_link_libraries(${name} PRIVATE graspd::${lib})
  endforeach()
endforeach()
add_subdirectory(reader) # the load tools' batched socket reads
add_subdirectory(load)   # the whole-daemon load tool
add_subdirectory(floor)  # the same path with no daemon work: its latency floor
