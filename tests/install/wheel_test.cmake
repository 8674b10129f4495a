# CTest script (cmake -P): the CMake half of `pip install .`, done by hand.
#
# `pip install .` runs scikit-build-core (pyproject.toml), which configures a fresh build
# directory of the source tree with its SKBUILD_* cache, builds build.targets, installs each of
# install.components into the wheel's platlib directory and zips that. Debian 12 has no
# scikit-build-core and this machine no package index, so this test does those steps itself,
# with the settings read from pyproject.toml (tests/install/skbuild_settings.py, tomllib), then
# imports the staged wheel root with Debian's python3 in an empty environment from outside the
# tree and compares extract() with the CLI (tests/install/wheel_check.py). Not covered: the PEP 517
# front end itself (pip, build isolation, downloading scikit-build-core and pybind11 from an
# index, the zip and its metadata); docs/python.md says so.
#
# Variables: SOURCE_DIR WORK_DIR PYTHON CLI CXX JOBS; LAUNCHER (e.g. ccache, may be empty);
# FLAGS_RELEASE (may be empty: then the build type's own flags, as pip would build).
cmake_minimum_required(VERSION 3.25)
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR}/run ${WORK_DIR}/home)

function(run)
  cmake_parse_arguments(R "" "DIR" "" ${ARGN})
  if(NOT R_DIR)
    set(R_DIR ${WORK_DIR})
  endif()
  execute_process(COMMAND ${R_UNPARSED_ARGUMENTS} RESULT_VARIABLE rc OUTPUT_VARIABLE out
    ERROR_VARIABLE err WORKING_DIRECTORY ${R_DIR})
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${R_UNPARSED_ARGUMENTS}\n${out}\n${err}")
  endif()
  set(out "${out}" PARENT_SCOPE)
endfunction()

# 1. What scikit-build-core would pass, for the interpreter the wheel is built for.
set(wheel ${WORK_DIR}/wheel)
run(${PYTHON} ${SOURCE_DIR}/tests/install/skbuild_settings.py ${SOURCE_DIR} ${WORK_DIR} ${WORK_DIR}/settings.cmake)
include(${WORK_DIR}/settings.cmake)

# 2. Configure a fresh build directory (CMaker.configure: -C the initial cache, the build type,
#    then the defines and cmake.args). The compiler and its launcher are the main build's, as a
#    user's CMAKE_ARGS would pass them.
set(extra -DCMAKE_CXX_COMPILER=${CXX})
if(LAUNCHER)
  list(APPEND extra -DCMAKE_CXX_COMPILER_LAUNCHER=${LAUNCHER})
endif()
if(FLAGS_RELEASE)
  # The one deviation from a pip build, for the cost of CI: see install.cmake.
  string(TOUPPER "${SK_BUILD_TYPE}" bt)
  list(APPEND extra "-DCMAKE_CXX_FLAGS_${bt}=${FLAGS_RELEASE}")
endif()
run(${CMAKE_COMMAND} -S ${SK_SOURCE_DIR} -B ${SK_BUILD_DIR} -C ${SK_BUILD_DIR}/CMakeInit.txt
    -DCMAKE_BUILD_TYPE:STRING=${SK_BUILD_TYPE} ${SK_CMAKE_ARGS} ${extra})

# 3. Build only build.targets (one `cmake --build --target` each, as scikit-build-core does).
if(NOT SK_TARGETS)
  message(FATAL_ERROR "pyproject.toml has no build.targets: the wheel would build everything")
endif()
foreach(t ${SK_TARGETS})
  run(${CMAKE_COMMAND} --build ${SK_BUILD_DIR} --target ${t} --parallel ${JOBS})
endforeach()

# 4. Install each of install.components into the wheel root.
set(strip "")
if(SK_STRIP)
  set(strip --strip)
endif()
foreach(c ${SK_COMPONENTS})
  run(${CMAKE_COMMAND} --install ${SK_BUILD_DIR} --prefix ${SK_INSTALL_PREFIX} --component ${c} ${strip})
endforeach()
foreach(pkg ${SK_PACKAGES})  # wheel.packages: copied by scikit-build-core, not by CMake
  get_filename_component(name ${pkg} NAME)
  file(COPY ${SOURCE_DIR}/${pkg}/ DESTINATION ${SK_PLATLIB_DIR}/${name})
endforeach()

# 5. The wheel holds the package and nothing else: no CLI, static library, headers, CMake
#    package or three.js (install.cmake is for `cmake --install`, not for a wheel).
file(GLOB_RECURSE files RELATIVE ${wheel} ${wheel}/platlib/* ${wheel}/data/* ${wheel}/headers/*
     ${wheel}/scripts/*)
foreach(f ${files})
  if(NOT f MATCHES "^platlib/featurelines/[^/]+$")
    message(FATAL_ERROR "the wheel would contain ${f}\n(all files: ${files})")
  endif()
endforeach()
foreach(f __init__.py __init__.pyi _core.pyi py.typed dask.py _core${SK_EXT_SUFFIX})
  if(NOT EXISTS ${SK_PLATLIB_DIR}/featurelines/${f})
    message(FATAL_ERROR "the wheel lacks featurelines/${f}\n(all files: ${files})")
  endif()
endforeach()

# 6. Import it as an installed wheel: PYTHONPATH the wheel root only, an empty environment, a
#    working directory outside the source and build trees.
run(/usr/bin/env -i PATH=/usr/bin:/bin HOME=${WORK_DIR}/home PYTHONPATH=${SK_PLATLIB_DIR}
    PYTHONNOUSERSITE=1 PYTHONDONTWRITEBYTECODE=1
    ${PYTHON} ${SOURCE_DIR}/tests/install/wheel_check.py ${SK_PLATLIB_DIR} ${SK_VERSION} ${CLI}
    DIR ${WORK_DIR}/run)
message(STATUS "${out}")
file(REMOVE_RECURSE ${WORK_DIR})
