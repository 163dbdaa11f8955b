# The Python module: `import fivebar` (docs/python.md). Built against
# Debian's /usr/bin/python3 (python3-dev, python3-numpy, pybind11-dev) unless
# Python_EXECUTABLE says otherwise. The package directory in the build tree,
# ${CMAKE_CURRENT_BINARY_DIR}, goes on PYTHONPATH.
if(NOT DEFINED Python_EXECUTABLE)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 CONFIG REQUIRED)

# No link-time optimisation: pybind11 adds it by default, but the module's
# one file only calls into the static libraries, which are not LTO objects;
# it only made the link recompile the binding code (about a minute).
if(NOT DEFINED CMAKE_INTERPROCEDURAL_OPTIMIZATION)
  set(CMAKE_INTERPROCEDURAL_OPTIMIZATION OFF)
endif()
pybind11_add_module(fivebar_python_core MODULE fivebar_module.cpp)
set_target_properties(fivebar_python_core PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/fivebar)
target_link_libraries(fivebar_python_core PRIVATE fivebar_validation fivebar_report fivebar_flags)
target_compile_definitions(fivebar_python_core PRIVATE FIVEBAR_VERSION="${PROJECT_VERSION}")
configure_file(fivebar/__init__.py ${CMAKE_CURRENT_BINARY_DIR}/fivebar/__init__.py COPYONLY)

if(FIVEBAR_INSTALL)
  set(_fivebar_python_dir ${CMAKE_INSTALL_LIBDIR}/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/site-packages/fivebar)
  install(TARGETS fivebar_python_core LIBRARY DESTINATION ${_fivebar_python_dir})
  install(FILES fivebar/__init__.py DESTINATION ${_fivebar_python_dir})
endif()

if(FIVEBAR_BUILD_TESTS)
  add_test(NAME python.pytest
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python.pytest PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};FIVEBAR_SCENARIO_DIR=${PROJECT_SOURCE_DIR}/scenarios;MPLBACKEND=Agg"
    TIMEOUT 900)
endif()
