# python: the native Python module `forage` (pybind11), a thin layer over the
# config loader, the trial pool and the trajectory recorder. Built when
# pybind11 and Debian's Python headers are there; not under the sanitizers,
# whose runtimes an uninstrumented python3 cannot load.
#
# The module is written to build/python/ (PYTHONPATH=build/python) and
# installed into Debian's python3 site directory by `cmake --install`.

# Debian's python3 (the one that sees python3-numpy), not a separate build
# that may come first on PATH.
if(NOT DEFINED PYTHON_EXECUTABLE)
  find_program(FORAGE_MODULE_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
  if(NOT FORAGE_MODULE_PYTHON)
    message(STATUS "forage Python module: no /usr/bin/python3, not built")
    return()
  endif()
  set(PYTHON_EXECUTABLE ${FORAGE_MODULE_PYTHON} CACHE FILEPATH "The python3 the module is built for")
endif()
find_package(pybind11 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(STATUS "forage Python module: pybind11 not found (scripts/install-deps installs "
                 "pybind11-dev), not built")
  return()
endif()

pybind11_add_module(forage_python MODULE
  module.cpp
  config_object.cpp
  genome_input.cpp
  evaluation.cpp
  recording.cpp
  run_options.cpp
)
set_target_properties(forage_python PROPERTIES
  OUTPUT_NAME forage
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
target_include_directories(forage_python PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(forage_python PRIVATE forage::worker_lib forage_warnings)

# Where Debian's python3 looks for modules under the install prefix
# (/usr/local/lib/python3.11/dist-packages for the default prefix).
set(FORAGE_PYTHON_INSTALL_DIR
    "lib/python${PYTHON_VERSION_MAJOR}.${PYTHON_VERSION_MINOR}/dist-packages"
    CACHE STRING "Install directory of the forage Python module, relative to the prefix")
install(TARGETS forage_python LIBRARY DESTINATION ${FORAGE_PYTHON_INSTALL_DIR})
install(FILES ${CMAKE_SOURCE_DIR}/scripts/forage_run.py ${CMAKE_SOURCE_DIR}/scripts/forage_genes.py
        DESTINATION ${FORAGE_PYTHON_INSTALL_DIR})
