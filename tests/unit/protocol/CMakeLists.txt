# Unit tests of protocol/: the graspd.v1 schema and the varint-delimited framing.
graspd_test(test_protocol SOURCES test_framing.cpp test_schema.cpp DEPS graspd::protocol TIMEOUT 60)
