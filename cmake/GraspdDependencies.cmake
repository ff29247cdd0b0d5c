# Every dependency is a Debian 12 package; scripts/setup.sh installs them all.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)
pkg_check_modules(HIDAPI REQUIRED IMPORTED_TARGET hidapi-hidraw)
pkg_check_modules(LIBURING REQUIRED IMPORTED_TARGET liburing)   # graspd's batched fan-out (server.io_uring)
find_package(Threads REQUIRED)
find_package(Protobuf REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
pkg_check_modules(NANOFLANN REQUIRED IMPORTED_TARGET nanoflann)   # header-only, 1.4.3 API
find_package(tomlplusplus REQUIRED)                               # tomlplusplus::tomlplusplus

# Asio standalone is header-only (libasio-dev).
find_path(ASIO_INCLUDE_DIR asio.hpp REQUIRED)
add_library(graspd_asio INTERFACE)
add_library(graspd::asio ALIAS graspd_asio)
target_include_directories(graspd_asio SYSTEM INTERFACE ${ASIO_INCLUDE_DIR})
target_compile_definitions(graspd_asio INTERFACE ASIO_STANDALONE ASIO_NO_DEPRECATED)
target_link_libraries(graspd_asio INTERFACE Threads::Threads)

if(GRASPD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  find_package(Python3 COMPONENTS Interpreter)
endif()
if(GRASPD_BENCH)
  find_package(benchmark REQUIRED)
endif()
