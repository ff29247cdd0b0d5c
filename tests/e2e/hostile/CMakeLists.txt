# The black-box suite of hostile and careless requests against a running graspd on emulated devices (the cases of
# hostile_requests.py's header), with a healthy subscriber and graspd's RSS watched throughout.
add_test(NAME e2e.hostile_requests
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/hostile_requests.py
          --graspd $<TARGET_FILE:graspd> --graspctl $<TARGET_FILE:graspctl>
          --pb2-dir ${CMAKE_BINARY_DIR}/tests/e2e/daemon/python --source ${PROJECT_SOURCE_DIR})
set_tests_properties(e2e.hostile_requests PROPERTIES TIMEOUT 90 LABELS e2e)
