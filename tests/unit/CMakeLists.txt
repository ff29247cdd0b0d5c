# Unit tests mirror the source tree: one folder per library, each with its own CMakeLists.txt.
graspd_add_child_folders()
