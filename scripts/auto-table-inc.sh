#!/usr/bin/env bash
# Regenerates src/shade_auto_table.inc, the measurements `shade --method auto`
# chooses from, by running the built-in benchmark corpus on this machine at
# the shininess values the error model reads (1, 64, 1000, 10000; see
# src/shade_auto.cpp and docs/accuracy.md). This script is the only way the
# file is made: run it on a quiet machine, since the ns column is timed.
# Usage: scripts/auto-table-inc.sh [build-dir]   (a Release build; takes a few minutes)
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build}"
bin="$build/cli/bumpkit"
[[ -x "$bin" ]] || { echo "no $bin: build first (cmake --build $build --target bumpkit_cli)" >&2; exit 1; }
tmp="$(mktemp)"
trap 'rm -f "$tmp"' EXIT
shininess="1,64,1000,10000"
"$bin" bench --corpus --corpus-dir testdata --sweep-shininess "$shininess" --save "$tmp" >/dev/null
head -1 "$tmp" | grep -q '^# bumpkit auto table v2:' || { echo "unexpected table format" >&2; exit 1; }
{
  echo "// Measured auto table (see shade_auto.cpp): bumpkit bench --corpus --corpus-dir testdata"
  echo "//   --sweep-shininess $shininess --save"
  echo "// on $(nproc) cores ($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')), $(date -u +%Y-%m-%d)."
  echo "// Made only by scripts/auto-table-inc.sh [build-dir]; do not edit."
  while IFS= read -r line; do printf '"%s\\n"\n' "$line"; done < "$tmp"
} > src/shade_auto_table.inc.new
mv src/shade_auto_table.inc.new src/shade_auto_table.inc
echo "wrote src/shade_auto_table.inc ($(grep -c '^"' src/shade_auto_table.inc) lines)"
