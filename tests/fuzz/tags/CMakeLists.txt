# fuzz_tags: the JSON-lines readers of matcher/tag_io.hpp (tags, match queries, answers) on arbitrary text;
# parse -> format -> parse must be identity. tag_io.cpp is compiled into the target so that it is instrumented.
graspd_fuzz_target(fuzz_tags SOURCES fuzz_tags.cpp ${PROJECT_SOURCE_DIR}/matcher/tag_io.cpp
  DEPS graspd::matcher nlohmann_json::nlohmann_json)
