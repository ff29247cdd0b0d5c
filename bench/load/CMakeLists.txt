# bench/load: graspd_load, the whole-daemon load tool (graspd as a child on ptys this tool writes; N subscribers).
add_executable(graspd_load graspd_load.cpp load_devices.cpp load_motion.cpp load_setup.cpp load_subscribers.cpp
                          load_tree.cpp prediction_scan.cpp)
target_compile_options(graspd_load PRIVATE ${GRASPD_WARNINGS})
target_link_libraries(graspd_load PRIVATE graspd::daemon graspd::matcher graspd::sim graspd::fusion
                      graspd::cyberglove graspd::gypsy graspd::transport graspd::protocol graspd::core CLI11::CLI11 fmt::fmt Threads::Threads
                      graspd_bench_reader)
target_compile_definitions(graspd_load PRIVATE
  GRASPD_LOAD_GRASPD="$<TARGET_FILE:graspd>"
  GRASPD_LOAD_SUBJECT="${CMAKE_SOURCE_DIR}/tests/fixtures/subjects/S01.toml")
add_dependencies(graspd_load graspd)
