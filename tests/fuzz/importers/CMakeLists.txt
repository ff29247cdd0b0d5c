# fuzz_importers: the importers' readers (Qualisys TSV, BVH) and the frames interchange on arbitrary text, and the
# gap filling, forward kinematics and segmentation on whatever they accept. The readers are compiled into the
# target so that they are instrumented.
graspd_fuzz_target(fuzz_importers SOURCES fuzz_importers.cpp ${PROJECT_SOURCE_DIR}/importers/qualisys_tsv.cpp
  ${PROJECT_SOURCE_DIR}/importers/bvh.cpp ${PROJECT_SOURCE_DIR}/importers/gaps.cpp
  ${PROJECT_SOURCE_DIR}/importers/segment.cpp ${PROJECT_SOURCE_DIR}/matcher/frames_io.cpp
  DEPS graspd::importers graspd::matcher nlohmann_json::nlohmann_json)
