# bench/floor: graspd_socket_floor, the latency floor of graspd's path (pty, hand-off, fan-out, client) with no
# daemon work; compare its figures with graspd_load's.
add_executable(graspd_socket_floor socket_floor.cpp)
target_compile_options(graspd_socket_floor PRIVATE ${GRASPD_WARNINGS})
target_link_libraries(graspd_socket_floor PRIVATE graspd::daemon graspd::transport graspd::protocol graspd::core CLI11::CLI11
                      fmt::fmt Threads::Threads graspd_bench_reader)
