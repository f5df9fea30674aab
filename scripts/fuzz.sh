#!/usr/bin/env bash
# Fuzzes every file reader (fuzz/, docs/reliability.md): installs clang 14 and libFuzzer (scripts/setup.sh),
# builds the libFuzzer targets into build-fuzz/ (clang, AddressSanitizer + UndefinedBehaviorSanitizer), writes the
# seed corpora and runs each target for SECONDS, one after another.
#   scripts/fuzz.sh [SECONDS] [TARGET...]    # SECONDS default 60; TARGET e.g. ply camera_json (default: all)
# Per target: the log in build-fuzz/fuzz-logs/<target>.log, the working corpus in build-fuzz/fuzz-corpus/<target>/,
# any crashing input in build-fuzz/fuzz-artifacts/. Exit 1 when a target found something.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true
CLOTHSENSE_EXTRA_PACKAGES="clang-14 libfuzzer-14-dev ${CLOTHSENSE_EXTRA_PACKAGES:-}" bash scripts/setup.sh

launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
CC=clang-14 CXX=clang++-14 cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=Debug "${launcher[@]}" \
  -DCLOTHSENSE_BUILD_FUZZ=ON -DCLOTHSENSE_BUILD_TESTS=OFF -DCLOTHSENSE_BUILD_APPS=OFF -DCLOTHSENSE_BUILD_EXAMPLES=OFF \
  -DCLOTHSENSE_BUILD_PYTHON=OFF -DCLOTHSENSE_FUZZ_SECONDS="$seconds" >/dev/null
# Two jobs at most: the fuzz build shares the 2-core machine.
cmake --build build-fuzz --parallel 2 --target clothsense_fuzz

targets=("$@")
if ((${#targets[@]} == 0)); then
  for f in fuzz/*_fuzz.cpp; do
    n=$(basename "$f" _fuzz.cpp)
    targets+=("$n")
  done
fi

mkdir -p build-fuzz/fuzz-logs
status=0
printf '%-20s %8s %12s %8s %8s  %s\n' target seconds executions cov ft findings
for t in "${targets[@]}"; do
  [[ -x build-fuzz/fuzz/clothsense_fuzz_$t ]] || { echo "fuzz: no target $t" >&2; exit 2; }
  log=build-fuzz/fuzz-logs/$t.log
  rc=0
  # ctest runs the target with the arguments fuzz/CMakeLists.txt gives it, after writing the seeds (Fuzz.seeds).
  ctest --test-dir build-fuzz -R "^Fuzz\\.$t\$" --output-on-failure -V >"$log" 2>&1 || rc=$?
  # ctest -V prefixes the target's lines with "<test number>: ".
  execs=$(sed -n 's/^\([0-9]*: \)\{0,1\}stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  last=$(grep -E '^([0-9]+: )?#[0-9]+' "$log" | tail -n 1 || true)
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$last")
  ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"$last")
  findings=none
  if [[ -z $execs ]]; then
    findings="did not run (see $log)"
    status=1
  elif ((rc != 0)); then
    findings="rc $rc: $(grep -m1 -E '==[0-9]+==ERROR|SUMMARY: |deadly signal|uncaught exception|timeout after|out-of-memory' "$log" || echo 'see log')"
    status=1
  fi
  printf '%-20s %8s %12s %8s %8s  %s\n' "$t" "$seconds" "${execs:-?}" "${cov:-?}" "${ft:-?}" "$findings"
done
exit "$status"
