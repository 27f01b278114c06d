#!/usr/bin/env bash
# Quick start, part 1: install the Debian packages, build bumpkit, and turn the
# bundled sample height map into a normal map. Run from anywhere, as root on
# a fresh Debian 12 machine (or with sudo available).
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DBUMPKIT_BUILD_TESTS=OFF >/dev/null
cmake --build build --target bumpkit_cli

mkdir -p out
# The Cube 2 planks' artist normal map uses DirectX green (Y down): match it.
./build/cli/bumpkit from-height testdata/wooden_planks_hm.png -o out/wooden_planks_n.png --y down
echo "normal map written to $(pwd)/out/wooden_planks_n.png"
