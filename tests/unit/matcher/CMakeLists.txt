# Unit tests of the matcher: tags, zones, interchange, the move tree against brute force, the tree file, live use.
file(GLOB MATCHER_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
graspd_test(matcher_tests SOURCES ${MATCHER_TEST_SOURCES} DEPS graspd::matcher)
