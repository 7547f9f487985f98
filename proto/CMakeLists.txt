# proto: forage.proto (config, genome, metrics; later the wire messages) and the
# config loader that turns a textproto into validated sim_core structs.
find_package(Protobuf REQUIRED)

# The generated code, in its own library so that it builds without our warning
# flags (protoc's output is not -Wshadow/-Wpedantic clean, and is not ours to fix).
# Its headers land in gen/forage/proto/ and are included as
# "forage/proto/forage.pb.h"; the include path is SYSTEM so that our -Werror
# targets that include them are not failed by warnings in generated code.
set(FORAGE_PROTO_GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${FORAGE_PROTO_GEN_DIR}/forage/proto)
add_library(forage_proto_messages STATIC forage.proto wire.proto)
protobuf_generate(TARGET forage_proto_messages LANGUAGE cpp
                  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
                  PROTOC_OUT_DIR ${FORAGE_PROTO_GEN_DIR}/forage/proto)
target_include_directories(forage_proto_messages SYSTEM PUBLIC ${FORAGE_PROTO_GEN_DIR})
target_link_libraries(forage_proto_messages PUBLIC protobuf::libprotobuf)

# The loader: our code, with our warnings.
add_library(forage_proto
  src/config_error.cpp
  src/config_loader.cpp
  src/convert.cpp
  src/experiment_checks.cpp
  src/flags.cpp
  src/genome_loader.cpp
  src/json_locations.cpp
  src/json_writer.cpp
  src/protocol.cpp
  src/read_file.cpp
  src/text_locations.cpp
  src/text_parser.cpp
)
add_library(forage::proto ALIAS forage_proto)
# The build id that master and workers compare (see forage/proto/protocol.h).
set_source_files_properties(src/protocol.cpp PROPERTIES
  COMPILE_DEFINITIONS "FORAGE_BUILD_ID=\"${FORAGE_BUILD_ID}\"")
target_include_directories(forage_proto PUBLIC include PRIVATE src)
target_link_libraries(forage_proto
  PUBLIC forage_proto_messages forage::sim_config protobuf::libprotobuf
  PRIVATE forage_warnings)
