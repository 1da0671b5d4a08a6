#!/usr/bin/env bash
# Configures (Ninja, Release) and builds hitch. Build directory: $HITCH_BUILD_DIR, default
# "build" under the repository root. Extra arguments are passed to the CMake configure step,
# e.g. `bash deploy/build.sh -DHITCH_WARNINGS_AS_ERRORS=ON`.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${HITCH_BUILD_DIR:-build}"
cd "$root"

generator=(-G Ninja)
if [[ -f "$build_dir/CMakeCache.txt" ]]; then
  # Already configured: keep its generator (CMake refuses to switch generators in place).
  generator=()
fi

cmake -S . -B "$build_dir" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release "$@"
cmake --build "$build_dir" -j"$(nproc)"
