#!/usr/bin/env bash
# Regenerates src/shade_auto_table.inc, the measurements `shade --method auto`
# chooses from, by running the built-in benchmark corpus on this machine.
# Usage: scripts/auto-table-inc.sh [build-dir]   (a Release build; takes about a minute)
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build}"
bin="$build/cli/bumpkit"
[[ -x "$bin" ]] || { echo "no $bin: build first (cmake --build $build)" >&2; exit 1; }
tmp="$(mktemp)"
trap 'rm -f "$tmp"' EXIT
"$bin" bench --corpus --corpus-dir testdata --save "$tmp" >/dev/null
{
  echo "// Measured auto table (see shade_auto.cpp): bumpkit bench --corpus --corpus-dir testdata --save"
  echo "// on $(nproc) cores ($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')), $(date -u +%Y-%m-%d). Regenerate with"
  echo "//   scripts/auto-table-inc.sh [build-dir]"
  while IFS= read -r line; do printf '"%s\\n"\n' "$line"; done < "$tmp"
} > src/shade_auto_table.inc
echo "wrote src/shade_auto_table.inc ($(grep -c '^"' src/shade_auto_table.inc) lines)"
