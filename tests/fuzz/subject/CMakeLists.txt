# fuzz_subject: parse_subject (TOML subject files) on arbitrary text; parse -> format -> parse must be identity.
# subject.cpp (and so toml++) is compiled into the target so that it is instrumented.
graspd_fuzz_target(fuzz_subject SOURCES fuzz_subject.cpp ${PROJECT_SOURCE_DIR}/core/subject.cpp
  DEPS graspd::core tomlplusplus::tomlplusplus)
