# Unit tests mirror the source tree: one folder per library, each with its own CMakeLists.txt.
graspd_subdirectories(capture core cyberglove daemon daemon_session drivers fusion gypsy importers install matcher mqtt
                      pipeline protocol recorder sim transport)
