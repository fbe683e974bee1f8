# Every .proto below here; generated at build time into build/generated/proto.
file(GLOB_RECURSE TENTACLE_PROTOS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.proto)
add_library(tentacle_proto STATIC)
add_library(tentacle::proto ALIAS tentacle_proto)
protobuf_generate(TARGET tentacle_proto LANGUAGE cpp PROTOS ${TENTACLE_PROTOS}
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_BINARY_DIR}/generated/proto)
target_sources(tentacle_proto PRIVATE ${TENTACLE_PROTOS})
target_include_directories(tentacle_proto SYSTEM PUBLIC ${CMAKE_BINARY_DIR}/generated/proto)
target_link_libraries(tentacle_proto PUBLIC protobuf::libprotobuf)
target_compile_options(tentacle_proto PRIVATE -w)
set_target_properties(tentacle_proto PROPERTIES POSITION_INDEPENDENT_CODE ON)

