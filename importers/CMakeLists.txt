# importers: lab recordings (Qualisys TSV marker exports, BVH with finger joints) → the frames interchange.
graspd_library(importers
  SOURCES bvh.cpp bvh_import.cpp gaps.cpp import_common.cpp map_reader.cpp marker_hand.cpp qualisys_import.cpp
          qualisys_tsv.cpp segment.cpp spread.cpp
  DEPS graspd::core graspd::matcher
  PRIVATE_DEPS tomlplusplus::tomlplusplus)
