#!/usr/bin/env bash
# Builds the libFuzzer target (preset `fuzz`) and runs it for SECONDS (default 60), seeded with
# the examples and the bad-input corpus. New inputs go to a scratch folder, never into the repo.
# Exit status is libFuzzer's: non-zero if it found a crash (the input is saved under build/fuzz).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
cmake --preset fuzz
cmake --build --preset fuzz
corpus=$(mktemp -d)
trap 'rm -rf "$corpus"' EXIT
build/fuzz/fuzz/fuzz_problem_loader "$corpus" examples tests/bad_inputs \
  -max_total_time="$seconds" -max_len=65536 -timeout=10 -rss_limit_mb=2048 \
  -artifact_prefix=build/fuzz/ -print_final_stats=1
