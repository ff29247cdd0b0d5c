# End-to-end tests of graspd: the Python client against an in-process server (the schema outside C++), and the
# graspd executable itself (config check, sd_notify, signals, systemd socket activation).
set(GRASPD_PB2_DIR ${CMAKE_CURRENT_BINARY_DIR}/python)
set(GRASPD_PB2 ${GRASPD_PB2_DIR}/graspd/v1/graspd_pb2.py)
add_custom_command(OUTPUT ${GRASPD_PB2}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${GRASPD_PB2_DIR}
  COMMAND protobuf::protoc --python_out=${GRASPD_PB2_DIR} -I ${PROJECT_SOURCE_DIR}/protocol
          ${PROJECT_SOURCE_DIR}/protocol/graspd/v1/graspd.proto
  DEPENDS ${PROJECT_SOURCE_DIR}/protocol/graspd/v1/graspd.proto
  COMMENT "protoc --python_out: graspd_pb2.py for the Python client")
add_custom_target(graspd_python_pb2 ALL DEPENDS ${GRASPD_PB2})

graspd_test(test_e2e_python_client SOURCES test_python_client.cpp ../../unit/daemon/test_client.cpp
  DEPS graspd::daemon nlohmann_json::nlohmann_json TIMEOUT 60)
add_dependencies(test_e2e_python_client graspd_python_pb2)
target_include_directories(test_e2e_python_client PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/daemon)
target_compile_definitions(test_e2e_python_client PRIVATE GRASPD_PB2_DIR="${GRASPD_PB2_DIR}")

graspd_test(test_e2e_graspd SOURCES test_graspd_binary.cpp ../../unit/daemon/test_client.cpp
  DEPS graspd::daemon TIMEOUT 60)
add_dependencies(test_e2e_graspd graspd graspctl)
target_include_directories(test_e2e_graspd PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/daemon)
target_compile_definitions(test_e2e_graspd PRIVATE GRASPD_EXE="$<TARGET_FILE:graspd>" GRASPCTL_EXE="$<TARGET_FILE:graspctl>")
