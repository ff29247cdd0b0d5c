# protocol: graspd/v1/*.proto (clients' schema, clip records) and varint-delimited framing with a size cap.
graspd_library(protocol SOURCES framing.cpp graspd/v1/clip.proto graspd/v1/graspd.proto graspd/v1/mqtt.proto
  DEPS graspd::core protobuf::libprotobuf fmt::fmt)
protobuf_generate(TARGET graspd_protocol LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR} PROTOC_OUT_DIR ${PROJECT_BINARY_DIR}/protocol)
target_include_directories(graspd_protocol PUBLIC ${PROJECT_BINARY_DIR}/protocol)
