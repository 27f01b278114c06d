#!/usr/bin/env bash
# Regenerates src/shade_auto_table.inc, the measurements `shade --method auto`
# chooses from, by running the built-in benchmark corpus on this machine at
# the shininess values the error model reads (1, 64, 1000, 10000; see
# src/shade_auto.cpp and docs/accuracy.md). This script is the only way the
# file is made: run it on a quiet machine, since the ns column is timed.
# Usage: scripts/auto-table-inc.sh [--times-from OLD.inc] [build-dir]
#   (a Release build; takes a few minutes on a quiet machine)
# --times-from OLD.inc: keep the ns_per_pixel column of an earlier table (v1 or
#   v2; a v1 row's time, measured at n = 64, stands for every n) and take only
#   the errors from this run: for a machine too busy to time, since the errors
#   do not depend on the machine. The header says which times were kept.
set -euo pipefail
cd "$(dirname "$0")/.."
times_from=""
if [[ "${1:-}" == "--times-from" ]]; then
  times_from="$(realpath "$2")"
  shift 2
  [[ -r "$times_from" ]] || { echo "cannot read $times_from" >&2; exit 1; }
fi
build="${1:-build}"
bin="$build/cli/bumpkit"
[[ -x "$bin" ]] || { echo "no $bin: build first (cmake --build $build --target bumpkit_cli)" >&2; exit 1; }
tmp="$(mktemp)"
trap 'rm -f "$tmp" "$tmp.t"' EXIT
shininess="1,64,1000,10000"
"$bin" bench --corpus --corpus-dir testdata --sweep-shininess "$shininess" --save "$tmp" >/dev/null
head -1 "$tmp" | grep -q '^# bumpkit auto table v2:' || { echo "unexpected table format" >&2; exit 1; }
times_note="times measured with the errors"
if [[ -n "$times_from" ]]; then
  # Rows of the old table: key scene,method,lut,interp,bits (and n for v2).
  awk -F, -v OFS=, '
    FNR == NR {
      line = $0; sub(/^"/, "", line); sub(/\\n"$/, "", line)
      if (line ~ /^#/ || line !~ /,/) next
      n = split(line, f, ",")
      if (n == 7) { v1[f[1] FS f[2] FS f[3] FS f[4] FS f[5]] = f[6] }
      else if (n == 9) { v2[f[1] FS f[3] FS f[4] FS f[5] FS f[6] FS f[2]] = f[7]
                         if (f[2] == 64) v1[f[1] FS f[3] FS f[4] FS f[5] FS f[6]] = f[7] }
      next
    }
    /^#/ { print; next }
    {
      key = $1 FS $3 FS $4 FS $5 FS $6
      if ((key FS $2) in v2) $7 = v2[key FS $2]
      else if (key in v1) $7 = v1[key]
      else { missing++ }
      print
    }
    END { if (missing) printf "%d rows kept this run'"'"'s time (not in the old table)\n", missing > "/dev/stderr" }
  ' "$times_from" "$tmp" > "$tmp.t"
  mv "$tmp.t" "$tmp"
  times_note="ns_per_pixel kept from $(basename "$times_from") ($(grep -m1 '^// on ' "$times_from" | sed 's#^// on ##; s#[.] Regenerate.*##'))"
fi
{
  echo "// Measured auto table (see shade_auto.cpp): bumpkit bench --corpus --corpus-dir testdata"
  echo "//   --sweep-shininess $shininess --save"
  echo "// on $(nproc) cores ($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')), $(date -u +%Y-%m-%d); $times_note."
  echo "// Made only by scripts/auto-table-inc.sh [build-dir]; do not edit."
  while IFS= read -r line; do printf '"%s\\n"\n' "$line"; done < "$tmp"
} > src/shade_auto_table.inc.new
mv src/shade_auto_table.inc.new src/shade_auto_table.inc
echo "wrote src/shade_auto_table.inc ($(grep -c '^"' src/shade_auto_table.inc) lines)"
