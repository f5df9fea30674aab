#!/usr/bin/env bash
# Installs every Debian package clothsense needs to build, test and run (DESIGN.md, "Dependencies").
# Idempotent: when everything is present it touches nothing and takes a second or two.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libopencv-dev libopencv-contrib-dev   # images, FH segmentation, StereoBM, SIFT, Canny, Harris, k-means
  libpng-dev libjpeg-dev                 # PNG and JPEG decoded with our own error handlers (core/image_file.cpp)
  libeigen3-dev                          # linear algebra, sparse Cholesky
  libsvm-dev                             # SVMs [Chang01]
  libnanoflann-dev                       # kd-tree
  libembree-dev                          # ray casting of the simulated sensors
  libcli11-dev nlohmann-json3-dev        # CLI and JSON
  libgtest-dev libbenchmark-dev          # tests and benchmarks
  pybind11-dev python3-dev python3-numpy python3-pytest  # the Python module (python/) and its tests
  chromium                               # headless browser: the demo page's browser test (slow label)
)
# Extra packages for optional, labelled checks (e.g. the browser test of the demo page) are listed
# in CLOTHSENSE_EXTRA_PACKAGES by the scripts that need them (scripts/fuzz.sh: clang-14 libfuzzer-14-dev).
if [[ -n "${CLOTHSENSE_EXTRA_PACKAGES:-}" ]]; then
  read -r -a extra <<<"$CLOTHSENSE_EXTRA_PACKAGES"
  packages+=("${extra[@]}")
fi

names=()
for p in "${packages[@]}"; do
  [[ $p == \#* ]] && continue
  names+=("$p")
done

missing=()
for p in "${names[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if ((${#missing[@]} == 0)); then
  echo "setup: all ${#names[@]} packages present"
  exit 0
fi

echo "setup: installing ${missing[*]}"
sudo=()
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "setup: need root (or sudo) to install packages" >&2; exit 1; }
  sudo=(sudo)
fi
export DEBIAN_FRONTEND=noninteractive
"${sudo[@]}" apt-get update -qq
"${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "setup: done"
