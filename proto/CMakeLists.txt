# fsi_proto: C++ code generated from the wire contract proto/fsi/v2/*.proto.
# Generated code is not project code: compiled without -Werror (no fsi_project_options).
file(GLOB FSI_PROTO_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fsi/v2/*.proto)
add_library(fsi_proto STATIC ${FSI_PROTO_FILES})
set_target_properties(fsi_proto PROPERTIES POSITION_INDEPENDENT_CODE ON)
protobuf_generate(
  TARGET fsi_proto
  LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
target_include_directories(fsi_proto SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(fsi_proto PUBLIC protobuf::libprotobuf)
