# Unit tests of daemon/: configuration, delivery policies, systemd glue, and the server over real sockets.
graspd_test(test_daemon_config SOURCES test_config.cpp DEPS graspd::daemon TIMEOUT 60)
graspd_test(test_daemon_queue SOURCES test_delivery_queue.cpp DEPS graspd::daemon TIMEOUT 60)
graspd_test(test_daemon_systemd SOURCES test_systemd_glue.cpp DEPS graspd::daemon TIMEOUT 60)
graspd_test(test_daemon_batch_send SOURCES test_batch_send.cpp test_server_io_uring_refused.cpp test_client.cpp DEPS graspd::daemon TIMEOUT 60)
graspd_test(test_daemon_server SOURCES test_server.cpp test_server_security.cpp test_server_load.cpp test_server_shards.cpp test_server_streams.cpp test_server_batch.cpp test_server_hardening.cpp test_client_library.cpp test_client.cpp DEPS graspd::daemon TIMEOUT 120)
graspd_test(test_daemon_device_can SOURCES test_device_manager_can.cpp DEPS graspd::daemon TIMEOUT 60)
# The pipeline's object with a grasp margin (SetObject.margin_m): zones of live predictions, status, errors.
graspd_test(test_daemon_object_margin SOURCES test_pipeline_object_margin.cpp
  DEPS graspd::daemon graspd::fusion graspd::matcher graspd::protocol graspd::core TIMEOUT 30)
# What the device manager logs and counts about a device it cannot open (a missing path, a non-tty, a comeback).
graspd_test(test_daemon_device_logging SOURCES test_device_manager_logging.cpp DEPS graspd::daemon TIMEOUT 60)
# The daemon's tree load verifies every section's checksum (a corrupt tree is refused; the loaded one stays).
graspd_test(test_daemon_tree_verify SOURCES test_pipeline_tree_verify.cpp
  DEPS graspd::daemon graspd::matcher graspd::core TIMEOUT 30)
