# worker: the library that runs trials for a master or locally, forage-sim and
# forage-worker.
add_library(forage_worker_lib
  src/reports/comparison_report.cpp
  src/cli/man_pages.cpp
  src/trials/metrics_proto.cpp
  src/reports/paired_comparison.cpp
  src/trials/parallel_trials.cpp
  src/reports/picture_file.cpp
  src/cli/sim_commands.cpp
  src/reports/svg_render.cpp
  src/trials/trial_executor.cpp
  src/reports/replay_page.cpp
  src/reports/trajectory_file.cpp
  src/reports/trial_summary.cpp
  src/reports/video_file.cpp
  src/service/worker_service.cpp
)
add_library(forage::worker_lib ALIAS forage_worker_lib)
target_include_directories(forage_worker_lib PUBLIC include PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
# The replay page's HTML, script and style, built into forage-sim.
include(${CMAKE_SOURCE_DIR}/cmake/embed_text.cmake)
forage_embed_text(${CMAKE_CURRENT_SOURCE_DIR}/replay/replay.html
                  ${CMAKE_CURRENT_BINARY_DIR}/generated/replay_template.inc kReplayTemplate)
find_package(cppzmq REQUIRED)
find_package(spdlog REQUIRED)
# Trajectory files are .npz, numpy's zip of arrays. Through pkg-config: Debian
# 12's libzip CMake package names tools (zipcmp, ...) that libzip-dev lacks.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
# Videos: librsvg rasterises each frame's SVG in-process (with cairo).
pkg_check_modules(RSVG REQUIRED IMPORTED_TARGET librsvg-2.0)
find_package(Boost REQUIRED)  # header-only Boost.Math: Student's t and normal tails
target_link_libraries(forage_worker_lib PUBLIC forage::sim_core forage::proto forage::common Threads::Threads
                                        cppzmq spdlog::spdlog PRIVATE Boost::headers PkgConfig::LIBZIP PkgConfig::RSVG forage_warnings)

add_executable(forage-sim sim_main.cpp)
target_link_libraries(forage-sim PRIVATE forage_worker_lib forage_warnings)

add_executable(forage-worker worker_main.cpp)
target_link_libraries(forage-worker PRIVATE forage_worker_lib forage_warnings)
