#!/usr/bin/env bash
# The default test run (as scripts/test.sh: every test not labelled "slow") on a build with AddressSanitizer and
# UndefinedBehaviorSanitizer (CMake option CLOTHSENSE_SANITIZE, build type Sanitize = -O1 -g1) in build-asan/.
# Any sanitizer report fails the test it comes from: memory errors, undefined behaviour, and leaks in our code.
# Arguments go to CMake's configure step. CI runs it after the normal tests (.ci/run).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
jobs=$(nproc 2>/dev/null || echo 2)
launcher=()
if command -v ccache >/dev/null; then
  launcher=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
start=$SECONDS
cmake -S . -B build-asan -G Ninja -DCLOTHSENSE_SANITIZE=ON -DCMAKE_BUILD_TYPE=Sanitize "${launcher[@]}" "$@" >/dev/null
cmake --build build-asan --parallel "$jobs"
built=$SECONDS
echo "sanitize: build $((built - start)) s"

# abort_on_error: a report ends the process with SIGABRT (a failed test, never a pass). detect_leaks: LeakSanitizer at
# exit. The Python tests add detect_leaks=0 (tests/CMakeLists.txt): there an uninstrumented python3 preloads the runtime.
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:check_initialization_order=1:strict_init_order=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# Leaks inside uninstrumented third-party libraries (not ours), each with its reason: scripts/sanitize.supp.
export LSAN_OPTIONS="suppressions=$PWD/scripts/sanitize.supp:print_suppressions=0"
# Timeout 3x test.sh's: the instrumented code runs ~2-3x slower.
ctest --test-dir build-asan --output-on-failure --label-exclude slow --parallel "$jobs" --timeout 1800
echo "sanitize: build $((built - start)) s, tests $((SECONDS - built)) s"
