#!/usr/bin/env bash
# Second README command: the same set-up if needed, a warnings-as-errors build, and the whole
# test suite through CTest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash viewer/setup.sh || echo "test: viewer packages not installed; the browser test will skip" >&2
cmake -S . -B build-test -DCMAKE_BUILD_TYPE=Release -DFL_WARNINGS_AS_ERRORS=ON >/dev/null
cmake --build build-test -j"$(nproc)"
cd build-test
ctest --output-on-failure -j"$(nproc)"
