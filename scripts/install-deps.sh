#!/usr/bin/env bash
# Installs every Debian 12 package bumpkit needs to build, test and benchmark.
# Run as root on a fresh machine; safe to re-run (apt skips what is present).
#   scripts/install-deps.sh          build + test dependencies
#   scripts/install-deps.sh --bench  also the tools the comparison benchmarks use
set -euo pipefail

packages=(
  build-essential cmake pkg-config git
  libopenimageio-dev   # all image I/O (pulls in OpenEXR and OpenColorIO)
  libopencolorio-dev   # all colour conversion
  libopenexr-dev       # float images, read/written through OIIO
  libcli11-dev         # command line
  libglm-dev           # vector math
  libfftw3-dev         # FFT/DCT Poisson solve of to-height
  libxxhash-dev        # content hashes of inputs (batch keys), XXH3 at memory speed
  libdeflate-dev       # own PNG codec: fast deflate (levels 2-9) and whole-image inflate
  libisal-dev          # own PNG codec: ISA-L igzip, the fastest deflate (level 1)
  zlib1g-dev           # own PNG codec: streaming inflate, Adler-32 combine
  libzstd-dev          # KTX2 outputs: Zstandard supercompression
  libastcenc-dev       # ASTC 4x4/5x5/6x6 KTX2 outputs and reading them (Arm's astcenc 4.2)
  ninja-build          # build tool; also the real ninja the --emit-ninja tests run
  libgtest-dev libgmock-dev  # tests
  libbenchmark-dev     # benchmarks
  clang-format         # formatting check run by the test suite
  clang-14 libclang-rt-14-dev  # sanitizer + libFuzzer stage of scripts/test.sh
  # Python bindings (python/, BUMPKIT_PYTHON) and their pytest suites (tests/python/)
  pybind11-dev python3-dev python3-numpy python3-pytest
)
if [[ "${1:-}" == "--bench" ]]; then
  # Baselines for docs/performance.md: oiiotool (decode+encode cost),
  # OpenCV/numpy (the script a technical artist would write), hyperfine.
  packages+=(openimageio-tools python3-opencv python3-numpy hyperfine time bc)
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  export DEBIAN_FRONTEND=noninteractive
  SUDO=""
  [[ $(id -u) -ne 0 ]] && SUDO="sudo"
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
