# master: the GA, the ZeroMQ dispatcher, the run store and forage-master.
# It never links the simulator (forage_sim_core): only configs, the RNG and
# protobuf messages (through forage::proto).
find_package(cppzmq REQUIRED)
find_package(spdlog REQUIRED)
find_package(SQLite3 REQUIRED)
# libsodium (ZeroMQ's own CURVE library): BLAKE2b digests of the run store's rows.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)  # CMA-ES's linear algebra
find_package(Boost REQUIRED)  # header-only Boost.Math: the t quantile of validation intervals

add_library(forage_master_lib
  src/output/console_progress.cpp
  src/dispatch/dispatcher.cpp
  src/dispatch/task_book.cpp
  src/dispatch/task_book_results.cpp
  src/run/evolution.cpp
  src/output/exporters.cpp
  src/optimiser/cma_es.cpp
  src/optimiser/cma_es_optimiser.cpp
  src/optimiser/ga.cpp
  src/optimiser/ga_optimiser.cpp
  src/optimiser/make_optimiser.cpp
  src/dispatch/local_workers.cpp
  src/cli/man_page.cpp
  src/cli/master_commands.cpp
  src/cli/run_session.cpp
  src/cli/open_run.cpp
  src/cli/status_command.cpp
  src/run/validation.cpp
  src/output/progress_log.cpp
  src/cli/report_command.cpp
  src/output/run_report.cpp
  src/store/run_lock.cpp
  src/store/run_store.cpp
  src/store/run_store_open.cpp
  src/run/run_verify.cpp
  src/output/terminal.cpp
  src/dispatch/worker_keys.cpp
)
add_library(forage::master_lib ALIAS forage_master_lib)
target_include_directories(forage_master_lib PUBLIC include PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
# The run report's HTML, script and style, built into forage-master.
include(${CMAKE_SOURCE_DIR}/cmake/embed_text.cmake)
forage_embed_text(${CMAKE_CURRENT_SOURCE_DIR}/report/report.html
                  ${CMAKE_CURRENT_BINARY_DIR}/generated/report_template.inc kReportTemplate)
target_link_libraries(forage_master_lib PUBLIC forage::proto forage::common cppzmq spdlog::spdlog SQLite::SQLite3 Eigen3::Eigen
                                        Threads::Threads PRIVATE PkgConfig::SODIUM Boost::headers forage_warnings)

add_executable(forage-master master_main.cpp)
target_link_libraries(forage-master PRIVATE forage_master_lib forage_warnings)
