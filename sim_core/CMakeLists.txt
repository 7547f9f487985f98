# sim_core: the pure simulation library. No I/O, protobuf, ZeroMQ, clocks or
# logging; links nothing but the C++ standard library.
#
# Two targets: forage_sim_config holds the plain config structs, their
# validation and the deterministic RNG (header), which the config loader and
# the master need; forage_sim_core is the simulator itself, which the master
# never links.
add_library(forage_sim_config src/config.cpp src/cluster_specs.cpp)
add_library(forage::sim_config ALIAS forage_sim_config)
# The gene table (forage/sim_core/genes.inc) comes from genes.json.
include(${CMAKE_SOURCE_DIR}/cmake/genes_header.cmake)
forage_write_genes_header(${CMAKE_CURRENT_SOURCE_DIR}/genes.json
                          ${CMAKE_CURRENT_BINARY_DIR}/generated/forage/sim_core/genes.inc)
target_include_directories(forage_sim_config PUBLIC include ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(forage_sim_config PRIVATE forage_warnings)

add_library(forage_sim_core
  src/metrics.cpp
  src/target_layout.cpp
  src/target_field.cpp
  src/world.cpp
  src/controller.cpp
  src/motion.cpp
  src/reference_stepper.cpp
  src/fast_stepper.cpp
  src/argos_motion.cpp
  src/argos_controller.cpp
  src/proximity_sensor.cpp
  src/body_motion.cpp
  src/iant_motion.cpp
  src/iant_controller.cpp
  src/trial.cpp
  src/state_digest.cpp
  src/trajectory.cpp
)
add_library(forage::sim_core ALIAS forage_sim_core)
target_include_directories(forage_sim_core PUBLIC include PRIVATE src)
target_link_libraries(forage_sim_core PUBLIC forage::sim_config PRIVATE forage_warnings)
# Determinism: -ffp-contract=off and -fno-fast-math come from the top-level
# CMakeLists.txt, for every target.
