# Core numerics, detection, tracing and the pipeline (one .cpp per stage).
list(APPEND FL_CORE_SOURCES
  src/cancel.cpp
  src/mesh.cpp
  src/normal_tensor.cpp
  src/saliency.cpp
  src/tensor_smoothing.cpp
  src/curvature.cpp
  src/detection.cpp
  src/tracing.cpp
  src/line_steps.cpp
  src/pipeline.cpp
  src/reorder.cpp
  src/parameters.cpp
  src/dihedral.cpp
  src/shallow_creases.cpp
  src/noise_estimate.cpp
  src/auto_mode.cpp
  src/outliers.cpp
)
list(APPEND FL_APP_SOURCES
  app/main.cpp
  app/cmd_extract.cpp
  app/extract_run.cpp
  app/cmd_batch.cpp
)
list(APPEND FL_TEST_SOURCES
  tests/mesh_test.cpp
  tests/reorder_test.cpp
  tests/normal_tensor_test.cpp
  tests/saliency_test.cpp
  tests/tensor_smoothing_test.cpp
  tests/curvature_test.cpp
  tests/detection_test.cpp
  tests/shallow_creases_test.cpp
  tests/noise_estimate_test.cpp
  tests/outliers_test.cpp
  tests/tracing_test.cpp
  tests/line_steps_test.cpp
  tests/cli_test.cpp
  tests/batch_test.cpp
  tests/accuracy_test.cpp
  tests/shared_data_test.cpp
)
