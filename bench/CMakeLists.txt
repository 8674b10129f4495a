# Google Benchmark targets (CGAL's Performance split): per-stage times on generated tori and
# parts, and an optional peer: CGAL's Monge jet fitting. CGAL is GPL: it is used ONLY by the
# optional featurelines_bench_cgal target below, never by featurelines::core or the CLI.
find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  message(STATUS "featurelines: Google Benchmark not found (libbenchmark-dev); benchmarks skipped")
  return()
endif()

add_executable(featurelines_bench bench_stages.cpp bench_common.cpp)
target_link_libraries(featurelines_bench PRIVATE featurelines::core benchmark::benchmark TBB::tbb)
fl_set_warnings(featurelines_bench)

find_package(CGAL QUIET)
if(CGAL_FOUND)
  include(CGAL_Eigen3_support OPTIONAL)
endif()
if(CGAL_FOUND AND TARGET CGAL::Eigen3_support)
  add_executable(featurelines_bench_cgal bench_cgal_jet.cpp bench_common.cpp)
  target_link_libraries(featurelines_bench_cgal PRIVATE featurelines::core CGAL::CGAL
    CGAL::Eigen3_support benchmark::benchmark TBB::tbb)
  fl_set_warnings(featurelines_bench_cgal)
else()
  message(STATUS "featurelines: CGAL (with Eigen support) not found; CGAL jet-fitting peer skipped")
endif()
