#!/usr/bin/env bash
# Every test: the release suite, the same suite under AddressSanitizer + UndefinedBehaviorSanitizer
# (preset debug), and the problem-loader fuzzer for FUZZ_SECONDS (default 60).
# Prints the ctest summaries; exits non-zero at the first failure.
set -euo pipefail
cd "$(dirname "$0")/.."
echo "== release build and tests"
# One command per line: under `set -e` a failure inside an && list (other than its last command)
# does not stop the script, so a broken build would have fallen through to the next stage.
cmake --preset release
cmake --build --preset release
ctest --preset release
echo "== release stage done at ${SECONDS} s"
echo "== sanitizer build (ASan + UBSan) and tests"
cmake --preset debug
cmake --build --preset debug
ctest --preset debug
echo "== sanitizer stage done at ${SECONDS} s"
echo "== fuzzing the problem loader for ${FUZZ_SECONDS:-60} s"
bash scripts/run-fuzz.sh "${FUZZ_SECONDS:-60}"
echo "== all stages done at ${SECONDS} s"
