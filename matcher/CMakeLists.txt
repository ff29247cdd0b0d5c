# matcher: tags and the tagger, the move tree and its file, the paper and blend queries, live matching, evaluation.
graspd_library(matcher
  SOURCES baseline.cpp blend.cpp brute_force.cpp bytes.cpp context.cpp eval.cpp eval_pose.cpp frames_data.cpp
          frames_io.cpp kd_index.cpp live_matcher.cpp move_tree.cpp synthetic.cpp tag.cpp tag_io.cpp tagger.cpp
          tree_build.cpp tree_file.cpp zones.cpp
  DEPS graspd::core PkgConfig::NANOFLANN nlohmann_json::nlohmann_json)
