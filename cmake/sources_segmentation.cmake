# From lines to faces: segmentation into regions, primitive fitting, fillets and chamfers, and
# their scoring against the generator's truth faces (issue 14).
list(APPEND FL_CORE_SOURCES
  src/primitive_fit.cpp
  src/segmentation.cpp
  src/evaluate_regions.cpp
)
list(APPEND FL_TEST_SOURCES
  tests/primitive_fit_test.cpp
  tests/segmentation_test.cpp
)
