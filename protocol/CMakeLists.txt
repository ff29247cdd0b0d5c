# protocol: graspd/v1/*.proto (clients' schema, clip records) and varint-delimited framing with a size cap.
file(GLOB GRASPD_PROTO_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/graspd/v1/*.proto)
file(GLOB GRASPD_PROTOCOL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
graspd_library(protocol SOURCES ${GRASPD_PROTOCOL_SOURCES} ${GRASPD_PROTO_FILES} DEPS graspd::core protobuf::libprotobuf fmt::fmt)
protobuf_generate(TARGET graspd_protocol LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR} PROTOC_OUT_DIR ${PROJECT_BINARY_DIR}/protocol)
target_include_directories(graspd_protocol PUBLIC ${PROJECT_BINARY_DIR}/protocol)
