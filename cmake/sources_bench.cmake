# `featurelines bench` (Table 2 accuracy, Table 3 speed) and its smoke test; the Google
# Benchmark targets live in bench/CMakeLists.txt. bench/bench_common.cpp is bench-only code
# compiled into the CLI and the tests, never into featurelines::core.
list(APPEND FL_APP_SOURCES
  app/cmd_bench.cpp
  bench/bench_common.cpp
)
list(APPEND FL_APP_DEFINITIONS FL_HAVE_BENCH_COMMAND)
list(APPEND FL_TEST_SOURCES
  tests/bench_test.cpp
  bench/bench_common.cpp
)
