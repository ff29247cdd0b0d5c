# Unit tests of the importers: the QTM TSV parser, gap filling, the marker hand model, segmentation, the marker map,
# the BVH reader and importer, and the dfki-pillow take (tests/fixtures/dfki-pillow).
graspd_test(importers_tests SOURCES bvh_test.cpp gaps_test.cpp marker_hand_test.cpp marker_map_test.cpp
  pillow_import_test.cpp qualisys_tsv_test.cpp segment_test.cpp
  DEPS graspd::importers)
