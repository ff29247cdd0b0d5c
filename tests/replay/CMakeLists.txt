# Replay regression suites: captures with expected outputs, one folder per device, each with its own CMakeLists.txt.
graspd_subdirectories(cyberglove gypsy)
