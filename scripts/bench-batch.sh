#!/usr/bin/env bash
# Batch throughput (docs/performance.md, section batch): N generated 1024x1024
# 16-bit height maps through from-height + shade, three ways, in one run:
#   1. one invocation per file, one at a time
#   2. xargs -P2 over single-file invocations
#   3. bumpkit batch --jobs 2
# then an unchanged second batch run (everything up to date).
# Usage: scripts/bench-batch.sh [build-dir] [count]     (defaults: build, 200)
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build}"
count="${2:-200}"
bin="$(cd "$build/cli" 2>/dev/null && pwd)/bumpkit"
[[ -x "$bin" ]] || { echo "no $build/cli/bumpkit: build first" >&2; exit 1; }
# Provenance for the report: the commit the build was configured from.
src="$(sed -n 's/^CMAKE_HOME_DIRECTORY:INTERNAL=//p' "$build/CMakeCache.txt" 2>/dev/null)"
commit="$(git -C "${src:-.}" rev-parse --short HEAD 2>/dev/null || echo unknown)"
[[ -z "$(git -C "${src:-.}" status --porcelain -- src include cli CMakeLists.txt 2>/dev/null)" ]] ||
  commit="$commit + uncommitted source changes"
load0="$(cut -d' ' -f1-3 /proc/loadavg)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/in"
for i in $(seq 1 "$count"); do
  printf '%s\n' "$i"
done | xargs -P 2 -I{} "$bin" synth --pattern noise --size 1024 --depth 16 --seed {} -o "$work/in/h{}.png" -q
# The chain every way runs: from-height then shade.
first=(from-height --strength 0.05)
rest=(then shade --ks 0.3)
now() { date +%s.%N; }
elapsed() { echo "$2 - $1" | bc -l; }

t0=$(now)
for f in "$work"/in/*.png; do
  "$bin" "${first[0]}" "$f" "${first[@]:1}" "${rest[@]}" -o "$work/seq_$(basename "$f")" -q
done
t1=$(now)
ls "$work"/in/*.png | xargs -P 2 -I{} sh -c '"$0" from-height "$1" --strength 0.05 then shade --ks 0.3 -o "$2/xargs_$(basename "$1")" -q' "$bin" {} "$work"
t2=$(now)
"$bin" batch "$work/in" --out "$work/batch/{stem}.png" --jobs 2 --quiet -- "${first[@]}" "${rest[@]}"
t3=$(now)
"$bin" batch "$work/in" --out "$work/batch/{stem}.png" --jobs 2 --quiet -- "${first[@]}" "${rest[@]}"
t4=$(now)
# The same bytes whichever way (the same chain, so the same hash in the metadata
# too): every output of the three ways is compared.
same=yes
for f in "$work"/in/*.png; do
  b="$(basename "$f")"
  if ! cmp -s "$work/batch/$b" "$work/xargs_$b" || ! cmp -s "$work/batch/$b" "$work/seq_$b"; then
    same=no
    break
  fi
done

seq_s=$(elapsed "$t0" "$t1"); xargs_s=$(elapsed "$t1" "$t2"); batch_s=$(elapsed "$t2" "$t3"); again_s=$(elapsed "$t3" "$t4")
printf '| way | seconds | files/s | vs one at a time |\n|---|---:|---:|---:|\n'
for row in "one invocation per file, one at a time:$seq_s" "xargs -P2 over single-file invocations:$xargs_s" "bumpkit batch --jobs 2:$batch_s" "bumpkit batch, second unchanged run:$again_s"; do
  name="${row%%:*}"; s="${row##*:}"
  printf '| %s | %.2f | %.1f | %.2fx |\n' "$name" "$s" "$(echo "$count / $s" | bc -l)" "$(echo "$seq_s / $s" | bc -l)"
done
echo
echo "$count files of 1024x1024, $(nproc) cores ($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')), build of $commit, $(date -u '+%Y-%m-%d %H:%M UTC'), load $load0 at start and $(cut -d' ' -f1-3 /proc/loadavg) at the end; all $count outputs byte-identical across the three ways: $same"
