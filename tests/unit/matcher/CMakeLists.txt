# Unit tests of the matcher: tags, zones, interchange, the move tree against brute force, the tree file, live use.
graspd_test(matcher_tests SOURCES blend_test.cpp eval_split_test.cpp frames_data_test.cpp frames_io_test.cpp
  hash_stream_test.cpp
  live_matcher_test.cpp move_tree_test.cpp tag_io_test.cpp tag_test.cpp test_baseline_test.cpp test_eval_test.cpp
  tree_file_test.cpp tree_payload_test.cpp zones_test.cpp
  DEPS graspd::matcher)
