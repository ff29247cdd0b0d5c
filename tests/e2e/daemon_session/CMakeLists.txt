# The recording session through graspd (a child process) on `graspctl emulate subject`'s ptys, over the Unix socket.
graspd_test(daemon_session_e2e_tests
  SOURCES session_e2e_test.cpp session_harness.cpp
  DEPS graspd::daemon graspd::recorder graspd::transport graspd::protocol graspd::core TIMEOUT 120)
add_dependencies(daemon_session_e2e_tests graspctl graspd)
