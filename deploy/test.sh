#!/usr/bin/env bash
# Installs the dependencies, builds, and runs the whole test suite. This is the README's test
# command and what .ci/run executes.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

# deploy/build.sh builds into $HITCH_BUILD_DIR (default "build"); test the same directory.
bash deploy/install-deps.sh && bash deploy/build.sh &&
  ctest --test-dir "${HITCH_BUILD_DIR:-build}" --output-on-failure -j2
