# graspd's recording host (capture/recording_host.*) on its own: what it logs about failed takes and sessions left in
# clips_dir, what status and resume replies say about them, and the reason a stop gives a running take.
graspd_test(test_daemon_session_host SOURCES test_session_host_recovery.cpp
  DEPS graspd::daemon graspd::recorder graspd::fusion graspd::protocol graspd::core TIMEOUT 30)
