#!/usr/bin/env bash
# Installs the packages (scripts/setup.sh), configures and builds clothsense into build/.
# Arguments go to CMake's configure step (e.g. -DCLOTHSENSE_BUILD_BENCH=ON). CLOTHSENSE_TARGETS (space-separated)
# builds only those targets, e.g. CLOTHSENSE_TARGETS=clothsense for the tool alone; default: everything.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
jobs=$(nproc 2>/dev/null || echo 2)
launcher=()  # ccache, when installed, shares object files between builds and worktrees
if command -v ccache >/dev/null; then
  launcher=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release "${launcher[@]}" "$@" >/dev/null
targets=()
if [[ -n "${CLOTHSENSE_TARGETS:-}" ]]; then
  read -r -a names <<<"$CLOTHSENSE_TARGETS"
  for t in "${names[@]}"; do targets+=(--target "$t"); done
fi
cmake --build build --parallel "$jobs" "${targets[@]}"
# The Python module: a .pth file in Debian's site folder points python3 at build/python, so that
# `python3 -c "import clothsense"` works after the set-up (as `pip install -e` would); skipped without root.
module=$(ls build/python/clothsense*.so 2>/dev/null | head -n 1 || true)
if [[ -n "$module" && -x /usr/bin/python3 ]]; then
  site=$(/usr/bin/python3 -c 'import sysconfig; print(sysconfig.get_path("purelib", "posix_local"))' 2>/dev/null || true)
  if [[ -n "$site" ]] && mkdir -p "$site" 2>/dev/null && [[ -w "$site" ]]; then
    echo "$PWD/build/python" >"$site/clothsense.pth"
  fi
fi
