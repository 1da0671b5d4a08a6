#!/usr/bin/env bash
# Instructions per centralized RTI controller step, counted by callgrind (exact and repeatable
# for the same binary and input, unlike times on this shared machine; docs/benchmarks.md).
#
# Builds hitch_step_profile (Release, in $HITCH_BUILD_DIR, default "build"), runs it under
# `valgrind --tool=callgrind --collect-atstart=no`: the program toggles collection on around
# controller->step() only, for K samples after a warm-up on the wet-grass figure-8. Prints the
# total Ir and Ir / K. Goal: <= 1.0 M instructions per step (N = 30).
#
# Usage: bash deploy/callgrind-step.sh [K] [warmup] [horizon_steps] [riccati|condensed]
#        [default|lag|paper]
# (defaults 200 300 30 riccati default: the steered-axle model, six states; lag: the same with
# the actuators' lag states, eight; paper: eq. (1), six states). Needs valgrind
# (apt-get install valgrind).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${HITCH_BUILD_DIR:-build}"
steps="${1:-200}"
warmup="${2:-300}"
horizon="${3:-30}"
qp="${4:-riccati}"
model="${5:-default}"
cd "$root"

if ! command -v valgrind >/dev/null; then
  echo "callgrind-step: valgrind is not installed (apt-get install valgrind)" >&2
  exit 1
fi

generator=(-G Ninja)
if [[ -f "$build_dir/CMakeCache.txt" ]]; then
  generator=()  # keep the generator of an existing build directory
fi
cmake -S . -B "$build_dir" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build_dir" --target hitch_step_profile

out_dir="$(mktemp -d)"
trap 'rm -rf "$out_dir"' EXIT
out="$out_dir/callgrind.out"
valgrind --tool=callgrind --collect-atstart=no --callgrind-out-file="$out" \
  "$build_dir/bench/hitch_step_profile" "$warmup" "$steps" "$horizon" "$qp" "$model" 2>"$out_dir/log" ||
  { cat "$out_dir/log" >&2; exit 1; }

# "summary: <Ir>" (or "totals:") is the count of everything collected, i.e. of the K steps.
total="$(awk '/^(summary|totals):/ { print $2; exit }' "$out")"
if [[ -z "$total" ]]; then
  echo "callgrind-step: no summary line in $out" >&2
  exit 1
fi
awk -v total="$total" -v k="$steps" -v n="$horizon" -v qp="$qp" -v model="$model" 'BEGIN {
  printf "centralized rti step, N = %d, qp %s, model %s: %d steps, %d instructions in total\n", n, qp, model, k, total
  printf "instructions per step: %.0f (%.3f M)\n", total / k, total / k / 1e6
  if (n == 30) printf "goal (N = 30): <= 1.0 M: %s\n", (total / k <= 1e6 ? "met" : "NOT met")
}'
