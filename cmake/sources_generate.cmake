# Generated shapes with exact truth, the evaluator and the lines JSON (owned by the generator work).
# Appending FL_HAVE_GENERATE to FL_APP_DEFINITIONS registers the generate/evaluate subcommands.
list(APPEND FL_CORE_SOURCES
  src/generate.cpp
  src/generate_parts.cpp
  src/lines.cpp
  src/evaluate.cpp
)
list(APPEND FL_APP_SOURCES
  app/cmd_generate.cpp
  app/cmd_evaluate.cpp
)
list(APPEND FL_APP_DEFINITIONS FL_HAVE_GENERATE)
list(APPEND FL_TEST_SOURCES
  tests/generate_test.cpp
  tests/evaluate_test.cpp
)
