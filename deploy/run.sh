#!/usr/bin/env bash
# Installs the dependencies, builds, and runs the paper's comparison:
#   ./build/server/app/hitch compare --scenario wet-grass [extra arguments]
# ($HITCH_BUILD_DIR replaces "build" when set, as in deploy/build.sh.)
# Extra arguments are appended, e.g. `bash deploy/run.sh --seed 3 --json compare.json`.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

bash deploy/install-deps.sh
bash deploy/build.sh
exec "./${HITCH_BUILD_DIR:-build}/server/app/hitch" compare --scenario wet-grass "$@"
