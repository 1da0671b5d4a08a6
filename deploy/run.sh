#!/usr/bin/env bash
# Installs the dependencies, builds, and starts the service on its embedded default:
#   ./build/server/app/hitch serve [extra arguments]
# i.e. the control runtime driving the virtual vehicle in-process over a socketpair (no CAN
# hardware needed), data in ./data. Stop it with Ctrl-C. ($HITCH_BUILD_DIR replaces "build"
# when set, as in deploy/build.sh.) Extra arguments are appended, e.g.
# `bash deploy/run.sh --config deploy/hitch.example.toml --telemetry-csv run.csv`.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

bash deploy/install-deps.sh
bash deploy/build.sh
exec "./${HITCH_BUILD_DIR:-build}/server/app/hitch" serve "$@"
