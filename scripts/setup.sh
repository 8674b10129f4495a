#!/usr/bin/env bash
# Installs the Debian packages featurelines needs (skipping those already present).
# Usage: scripts/setup.sh            core build + tests
#        FL_SETUP_EXTRAS=0 scripts/setup.sh   skip the optional render/viewer/bench extras
#        FL_SETUP_PYTHON=0 scripts/setup.sh   skip the Python module's packages
set -euo pipefail

core=(build-essential cmake pkg-config
      libeigen3-dev libtbb-dev libcli11-dev nlohmann-json3-dev libfast-float-dev
      libtinyobjloader-dev libyaml-cpp-dev libgtest-dev libgmock-dev libbenchmark-dev)
# The Python module (python/, docs/python.md) and its pytest suite, for Debian's /usr/bin/python3.
python=(python3-dev pybind11-dev python3-pybind11 python3-numpy python3-pytest)
# Optional parts: offscreen PNG rendering (OSMesa, libpng), the HTML viewer and its browser
# test (node, npm, chromium), the peer comparison in the benchmark (CGAL, header-only, used
# only by the optional bench target), matplotlib for the figure of docs/python.md, and Dask for
# featurelines.dask (docs/scale.md) and its test.
extras=(libosmesa6-dev libpng-dev chromium libcgal-dev python3-matplotlib python3-dask python3-distributed)

want=("${core[@]}")
if [ "${FL_SETUP_PYTHON:-1}" != 0 ]; then want+=("${python[@]}"); fi
if [ "${FL_SETUP_EXTRAS:-1}" != 0 ]; then
  want+=("${extras[@]}")
  # Node.js may come from elsewhere (e.g. a nodesource build that conflicts with Debian's npm):
  # ask Debian for it only when there is no working npm at all.
  if ! command -v npm >/dev/null 2>&1; then want+=(nodejs npm); fi
fi

missing=()
for p in "${want[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -gt 0 ]; then
  sudo_cmd=()
  if [ "$(id -u)" != 0 ]; then sudo_cmd=(sudo); fi
  echo "setup: installing ${missing[*]}" >&2
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
else
  echo "setup: all Debian packages present" >&2
fi
