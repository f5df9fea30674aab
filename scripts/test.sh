#!/usr/bin/env bash
# The default test run: packages, configure, build, then every test not labelled "slow".
# Slow tests: ctest --test-dir build -L slow
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
jobs=$(nproc 2>/dev/null || echo 2)
ctest --test-dir build --output-on-failure --label-exclude slow --parallel "$jobs" --timeout 600
