#!/usr/bin/env bash
# End to end: what a user feels, the whole process timed from outside, beside
# what they could run instead, all in one run (docs/performance.md, section
# end to end). Rewrites the block between the end-to-end markers.
#
#   scripts/bench-e2e.sh            measure, print the tables, update the doc
#   scripts/bench-e2e.sh --no-doc   measure and print only
#   scripts/bench-e2e.sh --big      also from-height on a 16384^2 16-bit PNG
#                                   (peak resident memory; adds ~2 minutes)
#
# Environment: BUILD_DIR (default <repo>/build, a Release build), RUNS
# (hyperfine runs per command, default 5, minimum 3). Needs the tools from
# `scripts/install-deps.sh --bench`. About 6 minutes on 2 cores.
#
# What is measured (hyperfine -N medians; peak RSS with GNU time):
#   1. start-up: bumpkit --version, from-height on a 16x16 PNG, oiiotool --version
#   2. from-height 4096^2 16-bit PNG -> 16-bit PNG, default and --compression 1,
#      against scripts/e2e_opencv_from_height.py (cv2.imread, Sobel, imwrite)
#   3. shade 2048^2 8-bit normal map -> 8-bit PNG preview, against
#      scripts/e2e_numpy_shade.py and oiiotool copying the map
#   4. convert --flip-y 4096^2 16-bit, against oiiotool re-encoding the file
#   5. 40 height maps of 512^2: batch --emit-ninja + ninja -j2 against
#      batch --jobs 2 (both from an empty output folder)
#   6. every subcommand at 4096^2 against its own reads and writes: the run's
#      wall time over the read and write time it reports with --timings
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BENCH_NAME=bench-e2e
# shellcheck source=SCRIPTDIR/bench-lib.sh
source "$ROOT/scripts/bench-lib.sh"
RUNS=${RUNS:-5}
BIG=0
args=()
for a in "$@"; do
  if [[ $a == --big ]]; then BIG=1; else args+=("$a"); fi
done
bench_args "${args[@]}"
((BIG)) && BENCH_ARGS="--big${BENCH_ARGS:+ $BENCH_ARGS}"
if ! [[ $RUNS =~ ^[0-9]+$ ]] || ((RUNS < 3)); then die "RUNS must be an integer >= 3 (got '$RUNS')"; fi

bench_check_build bumpkit_cli
for tool in oiiotool hyperfine ninja; do
  command -v "$tool" >/dev/null || die "$tool not found: run scripts/install-deps.sh --bench"
done
[[ -x /usr/bin/time ]] || die "GNU time (/usr/bin/time) not found: run scripts/install-deps.sh --bench"
bench_need_python cv2 numpy -- run scripts/install-deps.sh --bench
bench_tmp bumpkit-e2e
cd "$TMP"
B=$BUMPKIT

log "inputs..."
"$B" synth --pattern bumps --size 4096 --depth 16 -o h4k.png -q
"$B" synth --pattern bumps --size 16 --depth 16 -o h16.png -q
"$B" from-height h4k.png -o n4k.png -q
"$B" from-height h4k.png --depth half -o n4k.exr -q
"$B" synth --pattern noise --size 4096 --depth 16 --seed 7 -o d4k.png -q
"$B" from-height d4k.png -o detail4k.png -q
"$B" synth --pattern bumps --size 2048 --depth 16 -o h2k.png -q
"$B" from-height h2k.png --depth 8 -o n2k8.png -q
mkdir -p many
for i in $(seq 1 40); do echo "$i"; done |
  xargs -P 2 -I{} "$B" synth --pattern noise --size 512 --depth 16 --seed {} -o many/h{}.png -q

bench_start

# hyperfine one command, median seconds into $TMP/<name>.s
hf() {
  local name=$1
  shift
  hyperfine -N -w 1 -r "$RUNS" --export-json "$TMP/$name.json" "$@" >/dev/null 2>&1 ||
    die "hyperfine failed on: $*"
  "$PY" -c "import json,statistics,sys; r=json.load(open(sys.argv[1]))['results'][0]; print(statistics.median(r['times']))" \
    "$TMP/$name.json" >"$TMP/$name.s"
}
# like hf, with a shell command (pipelines, cleanup between runs)
hfs() {
  local name=$1 prep=$2
  shift 2
  hyperfine -w 1 -r "$RUNS" --prepare "$prep" --export-json "$TMP/$name.json" "$@" >/dev/null 2>&1 ||
    die "hyperfine failed on: $*"
  "$PY" -c "import json,statistics,sys; r=json.load(open(sys.argv[1]))['results'][0]; print(statistics.median(r['times']))" \
    "$TMP/$name.json" >"$TMP/$name.s"
}
rss() { /usr/bin/time -f %M "$@" 2>&1 >/dev/null | tail -n1 >"$TMP/rss.$RSS_NAME"; }

log "1. start-up..."
RUNS_SAVED=$RUNS
RUNS=$((RUNS * 6))
hf version "$B --version"
hf tiny "$B from-height h16.png -o t16.png -q"
hf oiio_version "oiiotool --version"
RUNS=$RUNS_SAVED
RSS_NAME=version rss "$B" --version

log "2. from-height 4096^2..."
hf fh "$B from-height h4k.png -o fh.png -q"
hf fh_fast "$B from-height h4k.png --compression 1 -o fh1.png -q"
hf fh_cv "$PY $ROOT/scripts/e2e_opencv_from_height.py h4k.png cv.png"
stat -c %s fh.png >size.fh
stat -c %s fh1.png >size.fh_fast
stat -c %s cv.png >size.fh_cv
RSS_NAME=fh rss "$B" from-height h4k.png -o fh.png -q

log "3. shade 2048^2..."
hf shade "$B shade n2k8.png -o s.png -q"
hf shade_np "$PY $ROOT/scripts/e2e_numpy_shade.py n2k8.png snp.png"
hf shade_oiio "oiiotool n2k8.png -o copy2k.png"

log "4. convert --flip-y 4096^2..."
hf convert "$B convert n4k.png --flip-y -o c.png -q"
hf convert_oiio "oiiotool n4k.png -o copy4k.png"

log "5. 40 files: ninja vs batch..."
"$B" batch many --out 'out/{stem}_n.png' --emit-ninja build.ninja --dry-run -q -- from-height
hfs ninja "rm -rf out" "ninja -j2 -f build.ninja"
hfs batch "rm -rf out" "$B batch many --out 'out/{stem}_n.png' --jobs 2 -q -- from-height"

log "6. subcommands against their own I/O..."
# name | command (each prints its --timings line on stderr)
subcommands=(
  "from-height|$B from-height h4k.png -o o_fh.png"
  "to-height|$B to-height n4k.png -o o_th.png"
  "polar|$B polar n4k.png -o o_polar.png"
  "convert|$B convert n4k.png --flip-y -o o_conv.png"
  "blend|$B blend n4k.png detail4k.png -o o_blend.png"
  "mip|$B mip n4k.png -o o_mip.exr"
  "compare|$B compare n4k.png detail4k.png"
  "validate|$B validate n4k.png"
  "shade|$B shade n4k.png -o o_shade.png"
)
: >"$TMP/sub.tsv"
for entry in "${subcommands[@]}"; do
  name=${entry%%|*}
  cmd=${entry#*|}
  hf "sub_$name" "$cmd -q"
  # The I/O time: medians over RUNS runs of what --timings reports.
  for _ in $(seq "$RUNS"); do
    $cmd --timings -q 2>&1 >/dev/null | sed -n 's/^bumpkit: timings: //p' || true
  done >"$TMP/timings_$name.txt"
  printf '%s\t%s\t%s\n' "$name" "$(cat "$TMP/sub_$name.s")" "$TMP/timings_$name.txt" >>"$TMP/sub.tsv"
done

if ((BIG)); then
  log "big: 16384^2 from-height..."
  "$B" synth --pattern noise --size 16384 --depth 16 -o h16k.png -q --compression 1 2>/dev/null ||
    "$B" synth --pattern noise --size 16384 --depth 16 -o h16k.png -q
  /usr/bin/time -f '%e %M' "$B" from-height h16k.png -o n16k.png -q 2>"$TMP/big.txt" || true
fi

bench_stop
bench_provenance src include cli CMakeLists.txt
bench_command RUNS=5
export BIG
bench_report <<'PYEOF'
import glob
out = []
w = out.append
def s(name): return float(open(f"{tmp}/{name}.s").read())
def size(name): return int(open(f"{tmp}/size.{name}").read())
def rss(name): return int(open(f"{tmp}/rss.{name}").read()) / 1024
def verdict(ok): return "**met**" if ok else "**not met**"

w(f"Measured {env['BK_DATE']} on {env['BK_NPROC']} cores ({env['BK_CPU']}), {env['BK_BUILD_TYPE']} "
  f"build of {env['BK_COMMIT']}; load average {env['BK_LOAD0']} at the start, {env['BK_LOAD1']} at "
  f"the end, CPU steal {env['BK_STEAL_PCT']}%. Command: `{env['BK_COMMAND']}`. Hyperfine medians "
  f"(`-N`, one warm-up); every row of a table in the same run.")
w("")
w("| work | bumpkit | baseline in the same run | ratio | target |")
w("|---|---:|---|---:|---|")
v, t, o = s("version"), s("tiny"), s("oiio_version")
w(f"| `bumpkit --version` | {v*1e3:.1f} ms ({rss('version'):.0f} MiB resident) | `oiiotool --version` {o*1e3:.0f} ms | {v/o:.3f}x | <= 20 ms and <= 0.1x: {verdict(v <= 0.020 and v/o <= 0.1)} |")
w(f"| from-height on a 16x16 PNG | {t*1e3:.1f} ms | `oiiotool --version` {o*1e3:.0f} ms | {t/o:.3f}x | <= 20 ms and <= 0.1x: {verdict(t <= 0.020 and t/o <= 0.1)} |")
fh, fh1, cv = s("fh"), s("fh_fast"), s("fh_cv")
w(f"| from-height 4096^2 16-bit PNG -> 16-bit PNG (default) | {fh:.2f} s, {size('fh')/1e6:.1f} MB, {rss('fh'):.0f} MiB peak | OpenCV script {cv:.2f} s, {size('fh_cv')/1e6:.1f} MB | {fh/cv:.2f}x | <= 0.5x: {verdict(fh/cv <= 0.5)} |")
w(f"| the same with `--compression 1` | {fh1:.2f} s, {size('fh_fast')/1e6:.1f} MB | OpenCV script | {fh1/cv:.2f}x | <= 0.3x, no larger: {verdict(fh1/cv <= 0.3 and size('fh_fast') <= size('fh_cv'))} |")
sh, np_, so = s("shade"), s("shade_np"), s("shade_oiio")
w(f"| shade 2048^2 8-bit normal map -> 8-bit PNG | {sh:.2f} s | numpy script {np_:.2f} s; oiiotool copy {so:.2f} s | {sh/np_:.2f}x numpy, {sh/so:.2f}x oiiotool | |")
c, co = s("convert"), s("convert_oiio")
w(f"| convert --flip-y 4096^2 16-bit PNG | {c:.2f} s | oiiotool re-encoding {co:.2f} s | {c/co:.2f}x | |")
n, b = s("ninja"), s("batch")
w(f"| 40 height maps of 512^2: `--emit-ninja` + `ninja -j2` | {n:.2f} s | `batch --jobs 2` {b:.2f} s | {n/b:.2f}x | <= 1.5x: {verdict(n/b <= 1.5)} |")
w("")
w("Every subcommand at 4096^2 against its own reads and writes: the wall time of the whole run "
  "(hyperfine median) over the time the same run spends reading its inputs and writing its "
  "outputs (median of what `--timings` reports over the same number of runs). Target: at most 1.3x.")
w("")
w("| subcommand | wall | read | write | wall / (read + write) | target |")
w("|---|---:|---:|---:|---:|---|")
import statistics
for line in open(f"{tmp}/sub.tsv"):
    name, wall, tf = line.rstrip("\n").split("\t")
    wall = float(wall)
    reads, writes = [], []
    for t in open(tf):
        f = dict(kv.split("=") for kv in t.split())
        reads.append(float(f["read"])); writes.append(float(f["write"]))
    if not reads:
        w(f"| {name} | {wall:.2f} s | | | (no --timings line) | |")
        continue
    r, wr = statistics.median(reads), statistics.median(writes)
    io = r + wr
    w(f"| {name} | {wall:.2f} s | {r:.2f} s | {wr:.2f} s | {wall/io:.2f}x | {verdict(wall/io <= 1.3)} |")
if env.get("BIG") == "1":
    secs, kb = open(f"{tmp}/big.txt").read().split()[-2:]
    mib = int(kb) / 1024
    w("")
    w(f"from-height on a 16384^2 16-bit PNG: {float(secs):.1f} s, peak resident {mib:.0f} MiB "
      f"(target <= 512 MiB: {verdict(mib <= 512)}).")
caution(w)
print("\n".join(out))
PYEOF
bench_write_doc "end to end"
bench_done
