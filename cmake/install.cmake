# `cmake --install`: the CLI, the library with its public headers, the CMake package
# (featurelinesConfig.cmake + version file, target featurelines::core), featurelines.pc, and
# three.js for `featurelines view` under share/featurelines/three (found from <prefix>/bin).
include(CMakePackageConfigHelpers)
set(FL_CMAKE_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/featurelines)

install(TARGETS featurelines RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS featurelines_core EXPORT featurelinesTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/featurelines DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  FILES_MATCHING PATTERN "*.h")
install(EXPORT featurelinesTargets NAMESPACE featurelines:: DESTINATION ${FL_CMAKE_INSTALL_DIR})

configure_package_config_file(cmake/featurelinesConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/featurelinesConfig.cmake INSTALL_DESTINATION ${FL_CMAKE_INSTALL_DIR})
# 0.x: a minor release may change the API.
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/featurelinesConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/featurelinesConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/featurelinesConfigVersion.cmake
        DESTINATION ${FL_CMAKE_INSTALL_DIR})

# pkg-config: the prefix is substituted at install time, so `cmake --install --prefix P` is right.
install(CODE "
  set(CMAKE_INSTALL_PREFIX \"\${CMAKE_INSTALL_PREFIX}\")
  set(CMAKE_INSTALL_LIBDIR \"${CMAKE_INSTALL_LIBDIR}\")
  set(CMAKE_INSTALL_INCLUDEDIR \"${CMAKE_INSTALL_INCLUDEDIR}\")
  set(PROJECT_DESCRIPTION \"${PROJECT_DESCRIPTION}\")
  set(PROJECT_VERSION \"${PROJECT_VERSION}\")
  configure_file(\"${CMAKE_CURRENT_SOURCE_DIR}/cmake/featurelines.pc.in\"
    \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR}/pkgconfig/featurelines.pc\" @ONLY)
  message(STATUS \"Installing: \$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR}/pkgconfig/featurelines.pc\")
")

# three.js (MIT) for the viewer: the modules `featurelines view` embeds and its licence, copied
# from viewer/node_modules (viewer/setup.sh) at install time. The installed binary looks in
# <bindir>/../share/featurelines/three before the source tree.
set(FL_THREE_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/viewer/node_modules/three)
if(TARGET featurelines_viewer)
  if(EXISTS ${FL_THREE_SOURCE_DIR}/build/three.module.js)
    install(FILES ${FL_THREE_SOURCE_DIR}/LICENSE ${FL_THREE_SOURCE_DIR}/package.json
      DESTINATION ${CMAKE_INSTALL_DATADIR}/featurelines/three)
    install(DIRECTORY ${FL_THREE_SOURCE_DIR}/build/ DESTINATION ${CMAKE_INSTALL_DATADIR}/featurelines/three/build
      FILES_MATCHING PATTERN "three.module.js" PATTERN "three.core.js")
    install(DIRECTORY ${FL_THREE_SOURCE_DIR}/examples/jsm/controls ${FL_THREE_SOURCE_DIR}/examples/jsm/lines
      DESTINATION ${CMAKE_INSTALL_DATADIR}/featurelines/three/examples/jsm)
  else()
    message(WARNING "featurelines: viewer/node_modules/three is missing (run viewer/setup.sh before "
      "configuring): an installed `featurelines view` will need --three DIR")
  endif()
endif()

# The install test (tests/install/install_test.cmake): install into a temporary prefix and use
# it as a consumer project, through pkg-config, the installed viewer and the Python module.
if(FL_BUILD_TESTS)
  set(_fl_python "")
  if(TARGET featurelines_python)
    set(_fl_python ${FL_PYTHON_FOR_TESTS})
  endif()
  add_test(NAME install_consumer
    COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}
            -DWORK_DIR=${CMAKE_BINARY_DIR}/install_test -DCXX=${CMAKE_CXX_COMPILER} -DPYTHON=${_fl_python}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/install/install_test.cmake)
  set_tests_properties(install_consumer PROPERTIES TIMEOUT 900 RUN_SERIAL ON)
endif()

# The wheel test (tests/install/wheel_test.cmake): what `pip install .` makes scikit-build-core
# do with pyproject.toml (a fresh configure with its SKBUILD_* cache and defines, build.targets,
# install.components into a wheel root), then the staged wheel imported by the module's
# interpreter in an empty environment and compared with the CLI. It compiles the library a
# second time (no ccache in CI), so FL_WHEEL_TEST_FLAGS replaces the build type's flags there:
# -O0 compiles about a quarter faster than -O3 (measured on five of the heaviest sources: 41 s
# against 54 s of CPU) and the check's two small extractions still take seconds; the outputs are
# compared byte for byte with the optimised CLI's all the same. Empty: the Release flags a pip
# build uses. Measured cost: docs/python.md.
if(FL_BUILD_TESTS AND TARGET featurelines_python)
  set(FL_WHEEL_TEST_FLAGS "-O0 -DNDEBUG" CACHE STRING
    "CMAKE_CXX_FLAGS_<BUILD_TYPE> of the wheel test's own build (empty: the build type's)")
  cmake_host_system_information(RESULT _fl_cores QUERY NUMBER_OF_LOGICAL_CORES)
  add_test(NAME install_wheel
    COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR} -DWORK_DIR=${CMAKE_BINARY_DIR}/wheel_test
            -DPYTHON=${FL_PYTHON_FOR_TESTS} -DCLI=$<TARGET_FILE:featurelines> -DCXX=${CMAKE_CXX_COMPILER}
            -DLAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER} -DJOBS=${_fl_cores} "-DFLAGS_RELEASE=${FL_WHEEL_TEST_FLAGS}"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/install/wheel_test.cmake)
  set_tests_properties(install_wheel PROPERTIES TIMEOUT 1800 RUN_SERIAL ON)
endif()
