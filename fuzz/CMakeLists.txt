# libFuzzer targets, one per reader (see fuzz/README.md). Clang only; built with
# -DFL_BUILD_FUZZ=ON. The reader sources are compiled straight into each target so that they
# carry the sanitizer instrumentation (featurelines_core itself is built without it).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "FL_BUILD_FUZZ needs clang (libFuzzer): CXX=clang++ cmake ...")
endif()

set(FL_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g -O1)
set(FL_FUZZ_IO_SOURCES)
foreach(source IN LISTS FL_IO_READER_SOURCES)
  list(APPEND FL_FUZZ_IO_SOURCES ${PROJECT_SOURCE_DIR}/${source})
endforeach()

foreach(format ply stl off obj)
  add_executable(fuzz_${format} fuzz_${format}.cpp ${FL_FUZZ_IO_SOURCES})
  target_include_directories(fuzz_${format} PRIVATE ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/src)
  target_compile_definitions(fuzz_${format} PRIVATE FL_VERSION="${PROJECT_VERSION}")
  target_compile_options(fuzz_${format} PRIVATE ${FL_FUZZ_FLAGS})
  target_link_options(fuzz_${format} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_${format} PRIVATE FastFloat::fast_float tinyobjloader::tinyobjloader_double)
  fl_set_warnings(fuzz_${format})
endforeach()
