#!/usr/bin/env bash
# The main job: installs the packages, configures and builds clothsense, then runs `clothsense demo` on its
# embedded default (a seeded laundry pile taken apart, classified, flattened and tracked; ≤ 5 minutes on two
# cores). Writes clothsense-demo/index.html and report.json. Arguments go to `clothsense demo` (see --help).
set -euo pipefail
cd "$(dirname "$0")/.."
CLOTHSENSE_TARGETS=clothsense bash scripts/build.sh  # the tool alone: the tests are the test command's
exec ./build/apps/clothsense/clothsense demo "$@"
