# The Python module pzt (pybind11): the libraries' entry points the program calls, numpy in and
# out. Built into build/python/pzt (PYTHONPATH=build/python), installed by cmake --install into
# PZT_PYTHON_INSTALL_DIR under the prefix. docs/python.md is its manual.
# Debian's interpreter, which python3-numpy and python3-pytest serve (a python3 earlier on PATH,
# e.g. pyenv's, may lack them); -DPython3_EXECUTABLE=... picks another.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 REQUIRED CONFIG)

# The module is a shared object holding the static libraries it calls, so they are compiled as
# position-independent code (the program links the same objects).
set(pzt_python_libraries pzt_core pzt_io pzt_models pzt_identify pzt_tune pzt_export)
set_target_properties(${pzt_python_libraries} PROPERTIES POSITION_INDEPENDENT_CODE ON)

set(pzt_python_package ${CMAKE_BINARY_DIR}/python/pzt)
# NO_EXTRAS: no link-time optimisation of the bindings (a minute of serial link on 2 cores for
# glue code; the libraries it calls are compiled as for the program either way).
pybind11_add_module(pzt_python MODULE NO_EXTRAS
  src/module.cpp
  src/logs.cpp
  src/identify.cpp
  src/simulate.cpp
  src/tune.cpp
  src/export.cpp)
target_include_directories(pzt_python PRIVATE src)
target_link_libraries(pzt_python PRIVATE pzt::identify pzt::tune pzt::exporter pzt::io pzt::models
                                         pzt::core pzt_warnings)
set_target_properties(pzt_python PROPERTIES OUTPUT_NAME _pzt LIBRARY_OUTPUT_DIRECTORY
                                            ${pzt_python_package})
# The package's Python files beside the extension, so that build/python imports as installed.
foreach(file __init__.py __init__.pyi py.typed)
  configure_file(pzt/${file} ${pzt_python_package}/${file} COPYONLY)
endforeach()

set(PZT_PYTHON_INSTALL_DIR
    "${CMAKE_INSTALL_LIBDIR}/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages"
    CACHE STRING "Where cmake --install puts the Python package pzt (relative: under the prefix)")
install(TARGETS pzt_python LIBRARY DESTINATION ${PZT_PYTHON_INSTALL_DIR}/pzt)
install(FILES pzt/__init__.py pzt/__init__.pyi pzt/py.typed
        DESTINATION ${PZT_PYTHON_INSTALL_DIR}/pzt)

if(PZT_BUILD_TESTS)
  # The suite runs the program beside the module (build/pzt) and compares their answers.
  add_test(NAME PythonModule
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(PythonModule PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;PZT_PROGRAM=$<TARGET_FILE:pzt>;PZT_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
    TIMEOUT 120)
endif()
