# End-to-end tests: processes over ptys and loopback, one folder per area, each with its own CMakeLists.txt.
graspd_subdirectories(calibrate cli clip_replay daemon daemon_session eval hostile import mqtt pipeline recorder session sim)
