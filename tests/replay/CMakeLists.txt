# Replay regression suites: captures with expected outputs, one folder per device, each with its own CMakeLists.txt.
graspd_add_child_folders()
