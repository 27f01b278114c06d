#!/usr/bin/env bash
# Quick start, part 2: install the Debian packages, build everything with
# warnings as errors, and run the whole test suite (unit, golden, CLI,
# formatting). This is what CI runs (.ci/run).
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/install-deps.sh
cmake -S . -B build-ci -G Ninja -DCMAKE_BUILD_TYPE=Release -DBUMPKIT_WERROR=ON
cmake --build build-ci
ctest --test-dir build-ci --output-on-failure -j "$(nproc)"
