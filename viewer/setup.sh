#!/usr/bin/env bash
# Installs the viewer's npm packages (three for `featurelines view`, playwright-core for the
# browser test) into viewer/node_modules, exactly as pinned in package-lock.json.
# Idempotent: does nothing when node_modules already matches the lock file.
set -euo pipefail
cd "$(dirname "$0")"
if ! command -v npm >/dev/null 2>&1; then
  echo "viewer/setup.sh: npm not found (scripts/setup.sh installs it); skipping" >&2
  exit 0
fi
if [ -d node_modules/three ] && [ -d node_modules/playwright-core ] &&
   [ node_modules/.package-lock.json -nt package-lock.json ]; then
  echo "viewer/setup.sh: node_modules up to date" >&2
  exit 0
fi
npm ci --no-audit --no-fund --loglevel=error
