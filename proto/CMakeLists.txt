# proto: forage.proto (config, genome, metrics; later the wire messages) and the
# config loader that turns a textproto into validated sim_core structs.
find_package(Protobuf REQUIRED)
find_package(cppzmq REQUIRED)  # libzmq: CURVE key pairs and Z85 (curve_keys.cpp)

# The generated code, in its own library so that it builds without our warning
# flags (protoc's output is not -Wshadow/-Wpedantic clean, and is not ours to fix).
# Its headers land in gen/forage/proto/ and are included as
# "forage/proto/forage.pb.h"; the include path is SYSTEM so that our -Werror
# targets that include them are not failed by warnings in generated code.
set(FORAGE_PROTO_GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${FORAGE_PROTO_GEN_DIR}/forage/proto)
add_library(forage_proto_messages STATIC forage.proto wire.proto reports.proto)
protobuf_generate(TARGET forage_proto_messages LANGUAGE cpp
                  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
                  PROTOC_OUT_DIR ${FORAGE_PROTO_GEN_DIR}/forage/proto)
target_include_directories(forage_proto_messages SYSTEM PUBLIC ${FORAGE_PROTO_GEN_DIR})
target_link_libraries(forage_proto_messages PUBLIC protobuf::libprotobuf)

# The loader: our code, with our warnings.
add_library(forage_proto
  src/argos_element.cpp
  src/argos_experiment.cpp
  src/config_error.cpp
  src/config_loader.cpp
  src/convert.cpp
  src/curve_keys.cpp
  src/experiment_checks.cpp
  src/genome_loader.cpp
  src/json_locations.cpp
  src/json_document.cpp
  src/profile_defaults.cpp
  src/protocol.cpp
  src/read_file.cpp
  src/text_locations.cpp
  src/text_parser.cpp
)
add_library(forage::proto ALIAS forage_proto)
# The build id that master and workers compare (see forage/proto/protocol.h),
# regenerated on every build; protocol.cpp recompiles only when it changes.
set(FORAGE_BUILD_ID_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/forage_build_id.h)
add_custom_target(forage_build_id
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DOUTPUT=${FORAGE_BUILD_ID_HEADER}
          -DVERSION=${PROJECT_VERSION} -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
          -DSETTINGS=${FORAGE_BUILD_SETTINGS}
          -P ${CMAKE_SOURCE_DIR}/cmake/build_id.cmake
  BYPRODUCTS ${FORAGE_BUILD_ID_HEADER}
  COMMENT "Computing the build id"
  VERBATIM)
add_dependencies(forage_proto forage_build_id)
target_include_directories(forage_proto PUBLIC include
  PRIVATE src ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(forage_proto
  PUBLIC forage_proto_messages forage::sim_config forage::common protobuf::libprotobuf
  PRIVATE forage_warnings cppzmq)
