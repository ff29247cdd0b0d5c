# fusion: device clock fitting, per-stream history, fused frames (pure).
graspd_library(fusion SOURCES clock.cpp fuser.cpp timeline.cpp DEPS graspd::core)
