#!/usr/bin/env bash
# The main job: packages, configure, build, then run clothsense on its embedded default.
# Until the end-to-end demo exists this prints the tool's help (see README.md).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
if ./build/apps/clothsense/clothsense demo --help >/dev/null 2>&1; then
  exec ./build/apps/clothsense/clothsense demo "$@"
fi
exec ./build/apps/clothsense/clothsense --help
