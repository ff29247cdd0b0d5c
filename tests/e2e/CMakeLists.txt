# End-to-end tests: processes over ptys and loopback, one folder per area, each with its own CMakeLists.txt.
graspd_add_child_folders()
