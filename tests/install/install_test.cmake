# CTest script (cmake -P): installs the build into a temporary prefix, then
#  1. configures, builds and runs tests/install/consumer with find_package(featurelines CONFIG),
#  2. compiles and runs the same program with the flags of pkg-config's featurelines.pc,
#  3. runs the installed `featurelines view` from an unrelated directory with no node_modules
#     and checks that it embedded the three.js installed under <prefix>/share/featurelines,
#  4. imports the installed Python module with the interpreter it was built for (if built), and
#     checks that under the default prefix /usr/local it is on that interpreter's own path.
# Variables: BUILD_DIR SOURCE_DIR WORK_DIR CXX PYTHON (may be empty).
cmake_minimum_required(VERSION 3.25)
file(REMOVE_RECURSE ${WORK_DIR})
set(prefix ${WORK_DIR}/prefix)

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err
    WORKING_DIRECTORY ${WORK_DIR})
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  set(out "${out}" PARENT_SCOPE)
endfunction()

file(MAKE_DIRECTORY ${WORK_DIR})
run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})
foreach(f bin/featurelines include/featurelines/pipeline.h include/featurelines/parameters.h
          lib/cmake/featurelines/featurelinesConfig.cmake
          lib/cmake/featurelines/featurelinesConfigVersion.cmake lib/pkgconfig/featurelines.pc)
  if(NOT EXISTS ${prefix}/${f})
    message(FATAL_ERROR "not installed: ${f}")
  endif()
endforeach()

# 1. CMake package.
run(${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/install/consumer -B ${WORK_DIR}/consumer
    -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_CXX_COMPILER=${CXX})
run(${CMAKE_COMMAND} --build ${WORK_DIR}/consumer)
run(${WORK_DIR}/consumer/consumer)
if(NOT out MATCHES "consumer ok 12")
  message(FATAL_ERROR "consumer (CMake) printed: ${out}")
endif()

# 2. pkg-config (static library: --static brings oneTBB and tinyobjloader).
find_program(PKG_CONFIG pkg-config)
if(PKG_CONFIG)
  set(ENV{PKG_CONFIG_PATH} ${prefix}/lib/pkgconfig)
  run(${PKG_CONFIG} --cflags --libs --static featurelines)
  string(STRIP "${out}" flags)
  separate_arguments(flags UNIX_COMMAND "${flags}")
  run(${CXX} -std=c++20 -O1 ${SOURCE_DIR}/tests/install/consumer/main.cpp -o ${WORK_DIR}/consumer_pc ${flags})
  run(${WORK_DIR}/consumer_pc)
  if(NOT out MATCHES "consumer ok 12")
    message(FATAL_ERROR "consumer (pkg-config) printed: ${out}")
  endif()
endif()

# 3. Installed viewer, from a directory far from the source tree, without FEATURELINES_THREE_DIR.
if(EXISTS ${prefix}/share/featurelines/three/build/three.module.js)
  unset(ENV{FEATURELINES_THREE_DIR})
  run(${prefix}/bin/featurelines generate cube -o cube.ply --resolution 4)
  run(${prefix}/bin/featurelines extract cube.ply -o out -q)
  run(${prefix}/bin/featurelines view out/cube.vertices.ply --lines out/cube.lines.json -o view.html)
  file(REAL_PATH ${prefix}/share/featurelines/three three_dir)
  string(FIND "${out}" "three.js from ${three_dir}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "installed view did not use ${three_dir}: ${out}")
  endif()
  file(SIZE ${WORK_DIR}/view.html size)
  if(size LESS 500000)
    message(FATAL_ERROR "view.html is only ${size} bytes (three.js not embedded?)")
  endif()
else()
  message(STATUS "three.js not installed (viewer/node_modules missing at configure time): view not checked")
endif()

# 4. Python module.
if(PYTHON AND EXISTS ${BUILD_DIR}/python/featurelines/__init__.py)
  file(GLOB_RECURSE init ${prefix}/lib/*.py)
  list(FILTER init INCLUDE REGEX "/featurelines/__init__\\.py$")
  list(LENGTH init n)
  if(NOT n EQUAL 1)
    message(FATAL_ERROR "the Python package is not installed under ${prefix}/lib")
  endif()
  get_filename_component(pkg ${init} DIRECTORY)
  get_filename_component(site ${pkg} DIRECTORY)
  set(ENV{PYTHONPATH} ${site})
  run(${PYTHON} -c "import featurelines as fl, sys; V, F, c, e = fl.generate('cube'); r = fl.extract(V, F); assert len(r.lines) == 12, r; assert fl.__file__.startswith(sys.argv[1]), fl.__file__; print('python ok')" ${site})
  unset(ENV{PYTHONPATH})
  # scripts/quickstart.sh installs under the default prefix and then `python3 -c "import
  # featurelines"` must work in a fresh shell: the package directory under /usr/local must be on
  # the interpreter's own path, with an empty environment.
  file(STRINGS ${BUILD_DIR}/CMakeCache.txt cached REGEX "^(FL_PYTHON_INSTALL_DIR|CMAKE_INSTALL_PREFIX):")
  foreach(line ${cached})
    string(REGEX REPLACE "^([A-Z_]+):[A-Z]+=(.*)$" "\\1;\\2" kv "${line}")
    list(GET kv 0 k)
    list(GET kv 1 v)
    set(cache_${k} "${v}")
  endforeach()
  file(RELATIVE_PATH rel ${prefix} ${site})
  if(NOT rel STREQUAL cache_FL_PYTHON_INSTALL_DIR)
    message(FATAL_ERROR "installed under ${rel}, FL_PYTHON_INSTALL_DIR is ${cache_FL_PYTHON_INSTALL_DIR}")
  endif()
  if(cache_CMAKE_INSTALL_PREFIX STREQUAL "/usr/local")
    run(/usr/bin/env -i ${PYTHON} -c "import sys; d = sys.argv[1]; assert d in sys.path, (d, sys.path)"
        /usr/local/${rel})
  endif()
endif()
file(REMOVE_RECURSE ${WORK_DIR})
