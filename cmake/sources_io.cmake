# Mesh readers and writers (owned by the I/O work).
# The readers alone (no TriMesh, no TBB) are what the fuzz targets compile with sanitizers.
set(FL_IO_READER_SOURCES
  src/io.cpp
  src/io_ply.cpp
  src/io_stl.cpp
  src/io_off.cpp
  src/io_obj.cpp
)
# The writers fill their records in parallel (TBB), so they stay out of the reader list.
list(APPEND FL_CORE_SOURCES
  ${FL_IO_READER_SOURCES}
  src/io_write.cpp
  src/io_ply_write.cpp
)
list(APPEND FL_TEST_SOURCES
  tests/io_test.cpp
)
