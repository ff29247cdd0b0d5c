# Unit tests for fusion/: device clocks, stream history, fused frames.
graspd_test(test_fusion_clock SOURCES clock_test.cpp DEPS graspd::fusion)
graspd_test(test_fusion_history SOURCES history_test.cpp DEPS graspd::fusion)
graspd_test(test_fusion_fuser SOURCES fuser_test.cpp DEPS graspd::fusion)
graspd_test(test_fusion_timeline SOURCES timeline_test.cpp DEPS graspd::fusion)
