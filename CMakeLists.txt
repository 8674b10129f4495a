cmake_minimum_required(VERSION 3.25)
project(featurelines VERSION 0.1.0 DESCRIPTION "Surface-feature lines on triangle meshes" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FL_BUILD_TESTS "Build the GoogleTest suite" ${PROJECT_IS_TOP_LEVEL})
option(FL_BUILD_BENCH "Build the benchmarks" ${PROJECT_IS_TOP_LEVEL})
option(FL_BUILD_RENDER "Build the offscreen PNG renderer (OSMesa + libpng)" ON)
option(FL_BUILD_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
option(FL_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
option(FL_BUILD_PYTHON "Build the Python module (pybind11; python/, docs/python.md)" ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(FastFloat REQUIRED)
find_package(tinyobjloader REQUIRED)

# Warnings are set per target, never globally.
function(fl_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  if(FL_WARNINGS_AS_ERRORS)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

include(GNUInstallDirs)

# The Python module links the static library into a shared object.
if(FL_BUILD_PYTHON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()

# Source lists live in one fragment per area (explicit lists, no globbing).
set(FL_CORE_SOURCES)
set(FL_APP_SOURCES)
set(FL_TEST_SOURCES)
set(FL_APP_DEFINITIONS)   # e.g. FL_HAVE_GENERATE, set by the fragments that provide a subcommand
set(FL_CORE_PRIVATE_LIBRARIES)  # extra private dependencies of the core named by a fragment
include(cmake/sources_core.cmake)
include(cmake/sources_io.cmake)
include(cmake/sources_generate.cmake)
include(cmake/sources_bench.cmake)
include(cmake/sources_segmentation.cmake)
include(cmake/sources_abc.cmake)

add_library(featurelines_core ${FL_CORE_SOURCES})
add_library(featurelines::core ALIAS featurelines_core)
# Installed as libfeaturelines and exported as featurelines::core (featurelinesConfig.cmake).
set_target_properties(featurelines_core PROPERTIES OUTPUT_NAME featurelines EXPORT_NAME core)
target_include_directories(featurelines_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# The header-only dependencies are used inside the library only: an installed static library
# does not make its users find them.
target_link_libraries(featurelines_core
  PUBLIC Eigen3::Eigen
  PRIVATE TBB::tbb $<BUILD_INTERFACE:nlohmann_json::nlohmann_json> $<BUILD_INTERFACE:FastFloat::fast_float>
          tinyobjloader::tinyobjloader_double $<BUILD_INTERFACE:${FL_CORE_PRIVATE_LIBRARIES}>)
target_compile_definitions(featurelines_core PUBLIC $<BUILD_INTERFACE:FL_VERSION="${PROJECT_VERSION}">)
fl_set_warnings(featurelines_core)
# Eq. (5)'s weights four at a time on x86-64 CPUs with AVX2, chosen at run time. No FMA and no
# contraction: the results must stay bit-identical to the SSE2 path.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64" AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_sources(featurelines_core PRIVATE src/tensor_smoothing_avx2.cpp)
  set_source_files_properties(src/tensor_smoothing_avx2.cpp PROPERTIES
    COMPILE_OPTIONS "-mavx2;-mno-fma;-ffp-contract=off")
  target_compile_definitions(featurelines_core PRIVATE FL_HAVE_AVX2_KERNEL)
endif()

# Optional offscreen renderer (issue: PNG renders).
if(FL_BUILD_RENDER AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cmake/sources_render.cmake)
  include(cmake/sources_render.cmake)
endif()

add_executable(featurelines ${FL_APP_SOURCES})
target_link_libraries(featurelines PRIVATE featurelines::core CLI11::CLI11 nlohmann_json::nlohmann_json TBB::tbb)
target_compile_definitions(featurelines PRIVATE ${FL_APP_DEFINITIONS})
fl_set_warnings(featurelines)
if(COMMAND fl_link_render)
  fl_link_render(featurelines)
endif()

if(FL_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_executable(featurelines_tests ${FL_TEST_SOURCES})
  target_link_libraries(featurelines_tests PRIVATE featurelines::core GTest::gtest GTest::gtest_main
    nlohmann_json::nlohmann_json TBB::tbb)
  target_compile_definitions(featurelines_tests PRIVATE
    FL_SHARED_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../shared/data"
    FL_CLI_PATH="$<TARGET_FILE:featurelines>" ${FL_APP_DEFINITIONS})
  add_dependencies(featurelines_tests featurelines)
  fl_set_warnings(featurelines_tests)
  if(COMMAND fl_link_render)
    fl_link_render(featurelines_tests)
  endif()
  gtest_discover_tests(featurelines_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endif()

if(FL_BUILD_BENCH AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()

if(FL_BUILD_FUZZ AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/CMakeLists.txt)
  add_subdirectory(fuzz)
endif()

if(FL_BUILD_PYTHON)
  add_subdirectory(python)
endif()

# The CLI, library, CMake package, .pc and three.js (not in a Python wheel: scikit-build-core
# sets SKBUILD and installs the python component only).
if(NOT SKBUILD)
  include(cmake/install.cmake)
endif()
