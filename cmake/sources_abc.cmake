# ABC models (Koch et al. 2019): feature YAML -> truth curves (yaml-cpp, Debian libyaml-cpp-dev),
# `featurelines abc-truth` and `featurelines bench abc` (registered from app/cmd_bench.cpp).
# See docs/generator.md, "ABC models".
find_package(yaml-cpp REQUIRED)
list(APPEND FL_CORE_SOURCES
  src/abc_truth.cpp
)
list(APPEND FL_CORE_PRIVATE_LIBRARIES yaml-cpp)
list(APPEND FL_APP_SOURCES
  app/cmd_abc_truth.cpp
  app/cmd_bench_abc.cpp
)
list(APPEND FL_APP_DEFINITIONS FL_HAVE_ABC)
list(APPEND FL_TEST_SOURCES
  tests/abc_truth_test.cpp
)
