# bench/reader: the load tools' batched socket reads (one io_uring call for the sockets epoll reports ready),
# shared by graspd_load and graspd_socket_floor so that both measure with the same client.
add_library(graspd_bench_reader STATIC recv_batch.cpp)
target_compile_options(graspd_bench_reader PRIVATE ${GRASPD_WARNINGS})
target_include_directories(graspd_bench_reader PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(graspd_bench_reader PRIVATE graspd::daemon PkgConfig::LIBURING)
