# One Catch2 executable per target, each registered with CTest case by case.
# Every test file lives in the folder of the target it tests, so adding a test
# means adding a file (the glob below picks it up at configure time).
find_package(Catch2 REQUIRED)
include(Catch)

add_library(forage_catch_main STATIC catch_main.cpp)
target_link_libraries(forage_catch_main PUBLIC Catch2::Catch2)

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
