#!/usr/bin/env bash
# Builds every host target and runs every test: the chair build (what goes onto
# the chair: no ODE, no simulator, checked), the default preset's ctest suite,
# the ThreadSanitizer stress tests, and a short libFuzzer corpus run.
set -euo pipefail
cd "$(dirname "$0")/.."
bash toolchain/setup.sh
JOBS=$(nproc)

echo "== chair preset: build, and check that nothing in it links ODE or the simulator"
cmake --preset chair >/dev/null
cmake --build --preset chair -j "$JOBS"
bash toolchain/check-chair-build.sh build/chair

echo "== default preset: build and ctest"
cmake --preset default >/dev/null
cmake --build --preset default -j "$JOBS"
ctest --preset default --output-on-failure -j "$JOBS"

echo "== tsan preset: concurrency tests"
cmake --preset tsan -DMARCA_FAST_TESTS_ONLY=ON >/dev/null
cmake --build --preset tsan -j "$JOBS" --target marca_all_tests
ctest --preset tsan -L tsan --output-on-failure -j "$JOBS"

echo "== fuzz preset: short corpus runs"
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz -j "$JOBS" --target marca_fuzzers
bash toolchain/fuzz.sh --seconds 15
