# One Catch2 executable per target, each registered with CTest case by case.
# Every test file lives in the folder of the target it tests, so adding a test
# means adding a file (the glob below picks it up at configure time).
find_package(Catch2 REQUIRED)
include(Catch)

add_library(forage_catch_main STATIC catch_main.cpp)
target_link_libraries(forage_catch_main PUBLIC Catch2::Catch2)
# Catch2's whole implementation lives in this one file; unoptimised it compiles
# in half the time, and the test runner's own speed does not matter.
target_compile_options(forage_catch_main PRIVATE -O0)

function(forage_add_test_suite name dir)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(${name} ${sources})
  target_link_libraries(${name} PRIVATE forage_catch_main forage_warnings ${ARGN})
  target_compile_definitions(${name} PRIVATE FORAGE_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                             FORAGE_BINARY_DIR="${CMAKE_BINARY_DIR}")
  # Each case runs as its own ctest test; scripts/test shuffles their order.
  catch_discover_tests(${name} TEST_PREFIX "${name}:" PROPERTIES TIMEOUT 300)
endfunction()

# common/'s own tests (tests/common/ also holds helpers the other suites share).
forage_add_test_suite(forage_common_tests common forage::common)
forage_add_test_suite(forage_sim_core_tests sim_core forage::sim_core)
# White-box unit tests of sim_core may include its private headers.
if(TARGET forage_sim_core_tests)
  target_include_directories(forage_sim_core_tests PRIVATE ${CMAKE_SOURCE_DIR}/sim_core/src)
endif()
if(TARGET forage_proto)
  forage_add_test_suite(forage_proto_tests proto forage::proto)
endif()
if(TARGET forage_worker_lib)
  forage_add_test_suite(forage_worker_tests worker forage::worker_lib)
endif()
if(TARGET forage_master_lib)
  forage_add_test_suite(forage_master_tests master forage::master_lib)
endif()

# Script tests (scripts/): Debian's python3, which sees python3-numpy/scipy/matplotlib.
find_program(DEBIAN_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(DEBIAN_PYTHON3)
  add_test(NAME scripts:forage_stats
           COMMAND ${DEBIAN_PYTHON3} -m unittest -v test_forage_stats
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}/tests/scripts)
  set_tests_properties(scripts:forage_stats PROPERTIES
                       ENVIRONMENT PYTHONPATH=${CMAKE_SOURCE_DIR}/scripts TIMEOUT 60)
  add_test(NAME scripts:paper_claims
           COMMAND ${DEBIAN_PYTHON3} -m unittest -v test_paper_claims
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}/tests/scripts)
  set_tests_properties(scripts:paper_claims PROPERTIES
                       ENVIRONMENT PYTHONPATH=${CMAKE_SOURCE_DIR}/scripts TIMEOUT 60)
  if(TARGET forage-master)
    add_test(NAME scripts:plot_run
             COMMAND ${CMAKE_SOURCE_DIR}/tests/scripts/test_plot_run.sh
                     $<TARGET_FILE:forage-master> ${CMAKE_SOURCE_DIR})
    set_tests_properties(scripts:plot_run PROPERTIES TIMEOUT 120)
  endif()
  if(TARGET forage-master AND TARGET forage-sim AND TARGET forage-worker)
    add_test(NAME scripts:reproduce_paper
             COMMAND ${DEBIAN_PYTHON3} -m unittest -v test_reproduce_paper
             WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}/tests/scripts)
    set_tests_properties(scripts:reproduce_paper PROPERTIES
                         ENVIRONMENT FORAGE_BUILD=${CMAKE_BINARY_DIR} TIMEOUT 600)
  endif()
  if(TARGET forage-sim)
    add_test(NAME scripts:fidelity_short
             COMMAND ${DEBIAN_PYTHON3} -m unittest -v test_fidelity
             WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}/tests/scripts)
    set_tests_properties(scripts:fidelity_short PROPERTIES
                         ENVIRONMENT "FORAGE_SIM=$<TARGET_FILE:forage-sim>;FORAGE_SOURCE=${CMAKE_SOURCE_DIR}"
                         TIMEOUT 900)
  endif()
endif()
if(TARGET forage-master AND TARGET forage-worker)
  add_test(NAME scripts:slurm_sbatch
           COMMAND ${CMAKE_SOURCE_DIR}/tests/scripts/test_slurm_sbatch.sh
                   ${CMAKE_SOURCE_DIR} $<TARGET_FILE_DIR:forage-master>)
  set_tests_properties(scripts:slurm_sbatch PROPERTIES TIMEOUT 120)
endif()

# The Python module against forage-sim (tests/python/), with Debian's python3
# that the module is built for.
if(TARGET forage_python AND TARGET forage-sim)
  add_test(NAME python:module
           COMMAND ${PYTHON_EXECUTABLE} -m unittest -v test_module
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}/tests/python)
  set_tests_properties(python:module PROPERTIES
                       ENVIRONMENT "PYTHONPATH=$<TARGET_FILE_DIR:forage_python>;FORAGE_BIN=$<TARGET_FILE_DIR:forage-sim>;FORAGE_SOURCE=${CMAKE_SOURCE_DIR}"
                       TIMEOUT 300)
endif()
# The replay page in headless Chromium (tests/browser/; skipped, saying so,
# where no chromium is installed), with Debian's python3 for PIL.
if(TARGET forage-sim AND DEBIAN_PYTHON3)
  add_test(NAME browser:replay
           COMMAND ${DEBIAN_PYTHON3} -m unittest -v test_replay
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}/tests/browser)
  set_tests_properties(browser:replay PROPERTIES
                       ENVIRONMENT "FORAGE_BIN=$<TARGET_FILE_DIR:forage-sim>;FORAGE_SOURCE=${CMAKE_SOURCE_DIR}"
                       TIMEOUT 300)
endif()
if(TARGET forage-master AND TARGET forage-sim AND TARGET forage-worker AND DEBIAN_PYTHON3)
  add_test(NAME browser:report
           COMMAND ${DEBIAN_PYTHON3} -m unittest -v test_report
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}/tests/browser)
  set_tests_properties(browser:report PROPERTIES
                       ENVIRONMENT "FORAGE_BIN=$<TARGET_FILE_DIR:forage-master>;FORAGE_SOURCE=${CMAKE_SOURCE_DIR}"
                       TIMEOUT 600)
endif()
if(TARGET forage-sim AND DEBIAN_PYTHON3)
  add_test(NAME scripts:video
           COMMAND ${DEBIAN_PYTHON3} -m unittest -v test_video
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}/tests/scripts)
  set_tests_properties(scripts:video PROPERTIES
                       ENVIRONMENT "FORAGE_BIN=$<TARGET_FILE_DIR:forage-sim>;FORAGE_SOURCE=${CMAKE_SOURCE_DIR}"
                       TIMEOUT 300)
endif()
if(TARGET forage-sim AND DEBIAN_PYTHON3)
  add_test(NAME scripts:shipped_outputs
           COMMAND ${DEBIAN_PYTHON3} -m unittest -v test_shipped_outputs
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}/tests/scripts)
  set_tests_properties(scripts:shipped_outputs PROPERTIES
                       ENVIRONMENT "FORAGE_BIN=$<TARGET_FILE_DIR:forage-sim>;FORAGE_SOURCE=${CMAKE_SOURCE_DIR}"
                       TIMEOUT 300)
endif()
# The paper's configs are generated (scripts/make-paper-configs, from the gene
# table among others): the committed files must be what the script writes.
if(DEBIAN_PYTHON3)
  add_test(NAME scripts:paper_configs_current
           COMMAND ${DEBIAN_PYTHON3} ${CMAKE_SOURCE_DIR}/scripts/make-paper-configs --check)
  set_tests_properties(scripts:paper_configs_current PROPERTIES TIMEOUT 60)
  # docs/config.md is generated from proto/forage.proto's comments: it must be current.
  add_test(NAME scripts:config_doc_current
           COMMAND ${DEBIAN_PYTHON3} ${CMAKE_SOURCE_DIR}/scripts/make-config-doc --check)
  set_tests_properties(scripts:config_doc_current PROPERTIES TIMEOUT 60)
endif()

if(TARGET forage-master AND TARGET forage-sim AND TARGET forage-worker)
  find_program(PYTHON3 python3)
  add_test(NAME scripts:cli_help
           COMMAND ${PYTHON3} -m unittest -v test_cli_help
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}/tests/scripts)
  set_tests_properties(scripts:cli_help PROPERTIES
                       ENVIRONMENT FORAGE_BIN=$<TARGET_FILE_DIR:forage-master> TIMEOUT 120)
  add_test(NAME scripts:terminal_pty
           COMMAND ${PYTHON3} -m unittest -v test_terminal_pty
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}/tests/scripts)
  set_tests_properties(scripts:terminal_pty PROPERTIES
                       ENVIRONMENT "FORAGE_BIN=$<TARGET_FILE_DIR:forage-master>;FORAGE_SOURCE=${CMAKE_SOURCE_DIR}"
                       TIMEOUT 180)
endif()

add_test(NAME scripts:argos_files
         COMMAND python3 -m unittest -v test_argos_files
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}/tests/scripts)
set_tests_properties(scripts:argos_files PROPERTIES
                     ENVIRONMENT FORAGE_SOURCE=${CMAKE_SOURCE_DIR} TIMEOUT 60)

if(TARGET forage-sim AND DEBIAN_PYTHON3)
  add_test(NAME scripts:compare_scipy
           COMMAND ${DEBIAN_PYTHON3} -m unittest -v test_compare_scipy
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}/tests/scripts)
  set_tests_properties(scripts:compare_scipy PROPERTIES
                       ENVIRONMENT "FORAGE_BIN=$<TARGET_FILE_DIR:forage-sim>;FORAGE_SOURCE=${CMAKE_SOURCE_DIR}"
                       TIMEOUT 120)
endif()

if(TARGET forage-master AND TARGET forage-sim AND TARGET forage-worker)
  add_test(NAME scripts:outputs_doc
           COMMAND python3 -m unittest -v test_outputs_doc
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}/tests/scripts)
  set_tests_properties(scripts:outputs_doc PROPERTIES
                       ENVIRONMENT "FORAGE_BIN=$<TARGET_FILE_DIR:forage-master>;FORAGE_SOURCE=${CMAKE_SOURCE_DIR}"
                       TIMEOUT 120)
endif()

if(TARGET forage-master AND TARGET forage-worker AND DEBIAN_PYTHON3)
  add_test(NAME scripts:sql_readers
           COMMAND ${DEBIAN_PYTHON3} -m unittest -v test_sql_readers
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}/tests/scripts)
  set_tests_properties(scripts:sql_readers PROPERTIES
                       ENVIRONMENT "FORAGE_BIN=$<TARGET_FILE_DIR:forage-master>;FORAGE_SOURCE=${CMAKE_SOURCE_DIR}"
                       TIMEOUT 120)
endif()

if(TARGET forage-master AND DEBIAN_PYTHON3)
  add_test(NAME scripts:install
           COMMAND ${CMAKE_SOURCE_DIR}/tests/scripts/test_install.sh ${CMAKE_SOURCE_DIR}
                   ${CMAKE_BINARY_DIR})
  set_tests_properties(scripts:install PROPERTIES TIMEOUT 180)
endif()

add_test(NAME scripts:build_id
         COMMAND ${CMAKE_SOURCE_DIR}/tests/scripts/test_build_id.sh ${CMAKE_SOURCE_DIR}
                 ${CMAKE_COMMAND})
set_tests_properties(scripts:build_id PROPERTIES TIMEOUT 60)

# No tracked file cites a document outside the repository or a developer's own paths.
# CONTRIBUTING.md's layout tables name real folders, and the code keeps its
# size bars (scripts/check-code-sizes).
if(DEBIAN_PYTHON3)
  add_test(NAME scripts:layout
           COMMAND ${DEBIAN_PYTHON3} -m unittest -v test_layout
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}/tests/scripts)
  set_tests_properties(scripts:layout PROPERTIES
                       ENVIRONMENT "FORAGE_SOURCE=${CMAKE_SOURCE_DIR}" TIMEOUT 60)
endif()

add_test(NAME scripts:format
         COMMAND ${CMAKE_SOURCE_DIR}/tests/scripts/test_format.sh ${CMAKE_SOURCE_DIR})
set_tests_properties(scripts:format PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77)

add_test(NAME scripts:self_contained
         COMMAND ${CMAKE_SOURCE_DIR}/tests/scripts/test_self_contained.sh ${CMAKE_SOURCE_DIR})
set_tests_properties(scripts:self_contained PROPERTIES TIMEOUT 60)

# The integration tests run the real binaries (FORAGE_BINARY_DIR/bin): build
# them first.
if(TARGET forage_worker_tests)
  add_dependencies(forage_worker_tests forage-worker forage-sim)
  if(TARGET forage-master)
    add_dependencies(forage_worker_tests forage-master)  # genome_inputs_cli_test makes a run
  endif()
endif()
if(TARGET forage_master_tests)
  add_dependencies(forage_master_tests forage-master forage-worker)
endif()
