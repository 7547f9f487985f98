cmake_minimum_required(VERSION 3.22)
project(forage VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Every executable lands in build/bin, so forage-master finds forage-worker beside it.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FORAGE_WERROR "Treat warnings as errors" OFF)
option(FORAGE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FORAGE_TSAN "Build with ThreadSanitizer (not with FORAGE_SANITIZE)" OFF)
if(FORAGE_SANITIZE AND FORAGE_TSAN)
  message(FATAL_ERROR "FORAGE_SANITIZE and FORAGE_TSAN exclude each other: use two build directories")
endif()
option(FORAGE_BUILD_TESTS "Build the Catch2 tests" ON)
# The Python module (python/) links the libraries into a shared object, so
# they are compiled as position-independent code; -fno-semantic-interposition
# keeps the calls within them as direct (and as inlinable) as in an executable.
# Not under the sanitizers: an uninstrumented python3 cannot load their runtimes.
option(FORAGE_PYTHON "Build the Python module (needs pybind11-dev and python3-dev)" ON)
if(FORAGE_PYTHON AND NOT FORAGE_SANITIZE AND NOT FORAGE_TSAN)
  set(FORAGE_BUILD_PYTHON ON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  add_compile_options(-fno-semantic-interposition)
else()
  set(FORAGE_BUILD_PYTHON OFF)
endif()

# Warnings are applied per target (forage_warnings), never globally, so that
# generated protobuf code can be compiled with its own flags.
add_library(forage_warnings INTERFACE)
target_compile_options(forage_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                                                 $<$<BOOL:${FORAGE_WERROR}>:-Werror>)
# GCC 12 reports false -Wrestrict overlaps inside libstdc++'s std::string
# concatenation (GCC bug 105329), so the check cannot be kept on with -Werror.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(forage_warnings INTERFACE -Wno-restrict)
endif()

if(FORAGE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # GCC warns that the sanitizers' instrumentation may make it report false
  # -Wmaybe-uninitialized (it does, in libstdc++'s <regex> and <functional>).
  target_compile_options(forage_warnings INTERFACE -Wno-maybe-uninitialized)
endif()

if(FORAGE_TSAN)
  # -U__SANITIZE_THREAD__: protobuf's map_field.h adds members under that
  # macro, so code built with it would not match the layout of Debian's
  # uninstrumented libprotobuf (google.protobuf.Struct, a map, crashes in it).
  # The instrumentation itself stays.
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer -U__SANITIZE_THREAD__)
  add_link_options(-fsanitize=thread)
  # GCC warns that TSan does not instrument std::atomic_thread_fence; forage uses none.
  target_compile_options(forage_warnings INTERFACE -Wno-maybe-uninitialized -Wno-tsan)
endif()

if(FORAGE_SANITIZE OR FORAGE_TSAN)
  # Line tables only (after the build type's -g, so it wins): the sanitizers'
  # reports still name every frame's file and line, and these builds compile
  # about a third faster than with full debug info.
  add_compile_options(-g1)
endif()

# The build id that master and workers compare (proto/PROTOCOL.md): computed at
# build time from the sources and these settings by cmake/build_id.cmake (see
# there).
string(TOUPPER "${CMAKE_BUILD_TYPE}" FORAGE_BUILD_TYPE_UPPER)
set(FORAGE_BUILD_SETTINGS
    "${CMAKE_BUILD_TYPE}|${CMAKE_CXX_COMPILER_ID}-${CMAKE_CXX_COMPILER_VERSION}|${CMAKE_SYSTEM_PROCESSOR}|flags=${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${FORAGE_BUILD_TYPE_UPPER}}|sanitize=${FORAGE_SANITIZE}|tsan=${FORAGE_TSAN}")

# The determinism contract: every target that computes or compares results
# (the simulator, the worker, and the master's GA and checks) rounds every
# floating-point operation on its own: no fused multiply-add contraction, no
# -ffast-math reassociation. Set for the whole tree so that no target can miss it.
add_compile_options(-ffp-contract=off -fno-fast-math)

find_package(Threads REQUIRED)

add_subdirectory(common)
add_subdirectory(sim_core)
add_subdirectory(proto)
add_subdirectory(worker)
if(FORAGE_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(EXISTS ${CMAKE_SOURCE_DIR}/master/CMakeLists.txt)
  add_subdirectory(master)
endif()

# Installed layout: the three binaries side by side (forage-master starts the
# forage-worker beside it), forage-plot-run with the gene table it reads, the
# Slurm launcher, the docs, man pages and bash completions.
include(GNUInstallDirs)
install(TARGETS forage-sim forage-worker RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(TARGET forage-master)
  install(TARGETS forage-master RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  include(cmake/cli_docs.cmake)
  forage_cli_docs()
endif()
install(PROGRAMS scripts/plot-run DESTINATION ${CMAKE_INSTALL_BINDIR} RENAME forage-plot-run)
install(FILES scripts/forage_genes.py DESTINATION ${CMAKE_INSTALL_DATADIR}/forage/python)
install(FILES sim_core/genes.json DESTINATION ${CMAKE_INSTALL_DATADIR}/forage)
install(PROGRAMS scripts/slurm/forage.sbatch DESTINATION ${CMAKE_INSTALL_DATADIR}/forage/slurm)
install(FILES scripts/slurm/README.md scripts/slurm/paper-sweep.txt
        DESTINATION ${CMAKE_INSTALL_DATADIR}/forage/slurm)
install(DIRECTORY configs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/forage/configs)
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})

# `cmake --build build --target config_doc` regenerates docs/config.md from
# proto/forage.proto's comments (a test fails while it is stale).
find_program(FORAGE_PYTHON3 python3)
if(FORAGE_PYTHON3)
  add_custom_target(config_doc
    COMMAND ${FORAGE_PYTHON3} ${CMAKE_SOURCE_DIR}/scripts/make-config-doc
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
    COMMENT "Writing docs/config.md from proto/forage.proto"
    VERBATIM)
endif()

# cpack -G DEB in the build directory makes a Debian package of the above.
set(CPACK_PACKAGE_NAME forage)
set(CPACK_PACKAGE_CONTACT "forage developers")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "Distributed evolution of ant-inspired swarm foraging strategies (CPFA / MPFA)")
set(CPACK_GENERATOR DEB)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "python3, python3-matplotlib, librsvg2-bin")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
include(CPack)

if(FORAGE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
