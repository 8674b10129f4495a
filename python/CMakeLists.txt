# The Python module `featurelines` (pybind11 over featurelines::core). Built into
# <build>/python/featurelines/ (importable with PYTHONPATH=<build>/python), installed into the
# interpreter's site directory under the prefix (FL_PYTHON_INSTALL_DIR). See docs/python.md.
#
# Debian's /usr/bin/python3 is the default interpreter (its numpy and pybind11 are the apt
# packages); another one is chosen with -DPython3_EXECUTABLE=... (it needs pybind11 and numpy).
if(NOT DEFINED Python3_EXECUTABLE AND NOT SKBUILD AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter of the featurelines module")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
if(Python3_FOUND)
  # Debian's python3-pybind11 puts its CMake package under the interpreter's dist-packages.
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pybind11; print(pybind11.get_cmake_dir())"
    OUTPUT_VARIABLE _fl_pybind11_dir OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  find_package(pybind11 2.10 CONFIG HINTS ${_fl_pybind11_dir})
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(WARNING "featurelines: Python 3 development files or pybind11 not found: the Python "
    "module is not built (install python3-dev pybind11-dev python3-pybind11 python3-numpy: "
    "scripts/setup.sh, or pass -DFL_BUILD_PYTHON=OFF)")
  return()
endif()

set(FL_PYTHON_FOR_TESTS ${Python3_EXECUTABLE} CACHE INTERNAL "the interpreter of the built module")
set(FL_PYTHON_PACKAGE_DIR ${CMAKE_BINARY_DIR}/python/featurelines)
# NO_EXTRAS: no LTO or strip, the module links the same objects as the CLI.
pybind11_add_module(featurelines_python MODULE NO_EXTRAS src/module.cpp)
set_target_properties(featurelines_python PROPERTIES OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${FL_PYTHON_PACKAGE_DIR})
target_link_libraries(featurelines_python PRIVATE featurelines::core)
fl_set_warnings(featurelines_python)

# The pure-Python part and the stubs are copied beside the extension, so that the build tree is
# a working package.
set(FL_PYTHON_FILES featurelines/__init__.py featurelines/__init__.pyi featurelines/_core.pyi
    featurelines/py.typed featurelines/dask.py)
set(_fl_copied)
foreach(_f ${FL_PYTHON_FILES})
  add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/python/${_f}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/${_f} ${CMAKE_BINARY_DIR}/python/${_f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${_f})
  list(APPEND _fl_copied ${CMAKE_BINARY_DIR}/python/${_f})
endforeach()
add_custom_target(featurelines_python_files ALL DEPENDS ${_fl_copied})
add_dependencies(featurelines_python featurelines_python_files)

# Install location: under scikit-build-core the wheel's root; otherwise the interpreter's
# platform site directory relative to the prefix (Debian: lib/python3.X/dist-packages, which is
# on /usr/bin/python3's path for the default prefix /usr/local).
if(SKBUILD)
  set(_fl_py_default ".")
else()
  execute_process(COMMAND ${Python3_EXECUTABLE} -c
    "import os, sysconfig as s; p = os.path.relpath(s.get_path('platlib', 'posix_prefix', vars={'platbase': '/', 'base': '/'}), '/'); print(p.replace('site-packages', 'dist-packages') if 'deb_system' in s.get_scheme_names() else p)"
    OUTPUT_VARIABLE _fl_py_default OUTPUT_STRIP_TRAILING_WHITESPACE)
endif()
set(FL_PYTHON_INSTALL_DIR ${_fl_py_default} CACHE STRING
  "Where the featurelines Python package is installed, relative to the prefix")
install(TARGETS featurelines_python LIBRARY DESTINATION ${FL_PYTHON_INSTALL_DIR}/featurelines COMPONENT python)
foreach(_f ${FL_PYTHON_FILES})
  install(FILES ${_f} DESTINATION ${FL_PYTHON_INSTALL_DIR}/featurelines COMPONENT python)
endforeach()

# pytest through CTest (Debian's python3-pytest), against the build tree and the CLI.
if(FL_BUILD_TESTS)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest, numpy"
    RESULT_VARIABLE _fl_no_pytest OUTPUT_QUIET ERROR_QUIET)
  if(_fl_no_pytest)
    message(WARNING "featurelines: pytest or numpy missing for ${Python3_EXECUTABLE}: the Python "
      "tests are not registered (scripts/setup.sh installs python3-pytest python3-numpy)")
  else()
    add_test(NAME python_pytest
      COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
    set_tests_properties(python_pytest PROPERTIES TIMEOUT 900
      ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;FL_CLI=$<TARGET_FILE:featurelines>;FL_SHARED_DATA_DIR=${CMAKE_SOURCE_DIR}/../shared/data;PYTHONDONTWRITEBYTECODE=1")
  endif()
endif()
