# Unit tests of daemon/: configuration, delivery policies, systemd glue, and the server over real sockets.
graspd_test(test_daemon_config SOURCES test_config.cpp DEPS graspd::daemon TIMEOUT 60)
graspd_test(test_daemon_queue SOURCES test_delivery_queue.cpp DEPS graspd::daemon TIMEOUT 60)
graspd_test(test_daemon_systemd SOURCES test_systemd_glue.cpp DEPS graspd::daemon TIMEOUT 60)
graspd_test(test_daemon_server SOURCES test_server.cpp test_server_security.cpp test_server_load.cpp test_server_shards.cpp test_server_streams.cpp test_client_library.cpp test_client.cpp DEPS graspd::daemon TIMEOUT 120)
graspd_test(test_daemon_device_can SOURCES test_device_manager_can.cpp DEPS graspd::daemon TIMEOUT 60)
