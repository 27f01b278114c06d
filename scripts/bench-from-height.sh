#!/usr/bin/env bash
# Measures `bumpkit from-height` against its baselines in one run and writes
# the results into docs/performance.md (between the from-height markers).
#
#   scripts/bench-from-height.sh            measure, print the tables, update the doc
#   scripts/bench-from-height.sh --no-doc   measure and print only
#
# Environment: BUILD_DIR (default <repo>/build, a Release build of bumpkit),
# RUNS (hyperfine runs per command, default 5, minimum 5), OCV_REPS (OpenCV
# timed repetitions, default 9). Needs the tools from
# `scripts/install-deps.sh --bench`. A full run takes about 4 minutes on 2 cores.
#
# What is measured (4096x4096 unless stated; medians throughout):
#   1. kernel in memory: tests/bumpkit_bench, sobel, 16-bit out, 1 and 2
#      threads, against BM_Memcpy of the same bytes in the same run;
#      1K/2K/4K/8K at 2 threads for time per pixel
#   2. OpenCV/numpy on the same heights (scripts/opencv_baseline.py)
#   3. end to end with hyperfine: bumpkit from-height vs oiiotool copies of
#      the height PNG (1 channel, and 3 channels like bumpkit's output), all at
#      PNG zlib level 6; peak RSS with GNU time
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BENCH_NAME=bench-from-height
# shellcheck source=SCRIPTDIR/bench-lib.sh
source "$ROOT/scripts/bench-lib.sh"
RUNS=${RUNS:-5}
OCV_REPS=${OCV_REPS:-9}
SIZE=4096
LEVEL=6  # PNG zlib level for every writer (OIIO's PNG default)

bench_args "$@"
if ! [[ $RUNS =~ ^[0-9]+$ ]] || ((RUNS < 5)); then die "RUNS must be an integer >= 5 (got '$RUNS')"; fi
if ! [[ $OCV_REPS =~ ^[0-9]+$ ]] || ((OCV_REPS < 3)); then die "OCV_REPS must be an integer >= 3"; fi

# --- preconditions ----------------------------------------------------------
bench_check_build --whole-build bumpkit_cli bumpkit_bench
for tool in oiiotool hyperfine; do
  command -v "$tool" >/dev/null || die "$tool not found: run scripts/install-deps.sh --bench"
done
[[ -x /usr/bin/time ]] || die "GNU time (/usr/bin/time) not found: run scripts/install-deps.sh --bench"
bench_need_python cv2 numpy -- run scripts/install-deps.sh --bench
bench_tmp bumpkit-bench
cd "$TMP"
bench_start

# --- 1 + 5: kernel in memory ------------------------------------------------
# BM_FromHeight args: size/threads/simd(1=auto)/type(1=u16)/kernel(1=sobel).
FILTER='^BM_Memcpy/4096/|^BM_FromHeight/(1024|2048|4096|8192)/2/1/1/1/|^BM_FromHeight/4096/1/1/1/1/'
log "kernel: bumpkit_bench (5 repetitions)..."
"$BENCH" --benchmark_filter="$FILTER" --benchmark_repetitions=5 \
  --benchmark_report_aggregates_only=true \
  --benchmark_out="$TMP/bench.json" --benchmark_out_format=json >"$TMP/bench.txt" 2>&1 ||
  {
    cat "$TMP/bench.txt" >&2
    die "bumpkit_bench failed"
  }

# --- 3 + 4: end to end ------------------------------------------------------
log "synth: ${SIZE}x${SIZE} 16-bit noise height map..."
"$BUMPKIT" synth --pattern noise --size "$SIZE" --depth 16 -q -o h.png

# Labels (first field) are what the report keys on; commands run in $TMP.
BK=$(printf '%q' "$BUMPKIT")
commands=(
  "bumpkit-t2|$BK from-height h.png -o n.png --compression $LEVEL --threads 2 -q"
  "bumpkit-t1|$BK from-height h.png -o n1.png --compression $LEVEL --threads 1 -q"
  "bumpkit-z0|$BK from-height h.png -o n0.png --compression 0 --threads 2 -q"
  "oiio-copy|oiiotool --threads 2 h.png --attrib png:compressionLevel $LEVEL -o copy.png"
  "oiio-copy3|oiiotool --threads 2 h.png --ch 0,0,0 --chnames R,G,B --attrib png:compressionLevel $LEVEL -o copy3.png"
)
hf_args=()
for c in "${commands[@]}"; do hf_args+=(--command-name "${c%%|*}" "${c#*|}"); done
log "end to end: hyperfine, ${#commands[@]} commands x (1 warm-up + $RUNS runs)..."
hyperfine --warmup 1 --runs "$RUNS" --style basic --export-json "$TMP/hyperfine.json" \
  "${hf_args[@]}" >&2

log "peak memory: GNU time..."
: >"$TMP/rss.txt"
for c in "${commands[@]}"; do
  label=${c%%|*}
  [[ $label == bumpkit-z0 ]] && continue
  /usr/bin/time -v -o "$TMP/time.txt" bash -c "${c#*|}" >/dev/null 2>&1 ||
    die "command failed under GNU time: ${c#*|}"
  echo "$label $(sed -n 's/.*Maximum resident set size (kbytes): //p' "$TMP/time.txt")" >>"$TMP/rss.txt"
done
for f in h.png n.png n0.png copy.png copy3.png; do
  echo "$f $(stat -c %s "$f")"
done >"$TMP/sizes.txt"

# --- 2: OpenCV baseline (same heights; --check: same result as bumpkit) -----
log "OpenCV baseline: $OCV_REPS repetitions after a warm-up..."
"$PY" "$ROOT/scripts/opencv_baseline.py" --input h.png --reps "$OCV_REPS" --check n.png --json \
  >"$TMP/opencv.json"

bench_stop

# --- report -----------------------------------------------------------------
bench_provenance src include cli tests cmake CMakeLists.txt
bench_command RUNS=5 OCV_REPS=9
export BK_LEVEL=$LEVEL BK_SIZE=$SIZE BK_RUNS=$RUNS

bench_report <<'PYEOF'
import statistics

size = int(env["BK_SIZE"])
mpix4k = size * size * 1e-6

load_bench("bench.json")
def kern(size, threads):
    return get(f"BM_FromHeight/{size}/{threads}/1/1/1")
k2 = kern(size, 2)["median"]["Mpix/s"]
k1 = kern(size, 1)["median"]["Mpix/s"]
mem = mpix(f"BM_Memcpy/{size}")
def cv_pct(entry):  # coefficient of variation of the real time, in %
    return 100 * entry["cv"]["real_time"]

hf = {r["command"]: r for r in json.load(open(f"{tmp}/hyperfine.json"))["results"]}
def med(label): return hf[label]["median"]
rss = dict(l.split() for l in open(f"{tmp}/rss.txt"))
sizes = {k: int(v) for k, v in (l.split() for l in open(f"{tmp}/sizes.txt"))}
ocv = json.load(open(f"{tmp}/opencv.json"))

lvl = env["BK_LEVEL"]
bk, bk1, bk0 = med("bumpkit-t2"), med("bumpkit-t1"), med("bumpkit-z0")
cp1, cp3 = med("oiio-copy"), med("oiio-copy3")
ocv_x = k2 / ocv["mpix_per_s"]
mb = lambda b: f"{b / 1e6:.1f} MB"
rss_mb = lambda label: f"{int(rss[label]) / 1024:.0f} MiB"
rng = lambda label: f"{hf[label]['min']:.2f}–{hf[label]['max']:.2f}"

out = []
w = out.append
w(f"Measured {env['BK_DATE']} on `nproc` = {env['BK_NPROC']} ({env['BK_CPU']}), "
  f"{env['BK_BUILD_TYPE']} build of {env['BK_COMMIT']}; {size}x{size} unless stated. "
  f"Command: `{env['BK_COMMAND']}` (run time {env['BK_SECONDS']} s, "
  f"load average {env['BK_LOAD0'].split()[0]} at start and {env['BK_LOAD1']} at the end, "
  f"CPU steal {env['BK_STEAL_PCT']}%).")
w("")
w("**In memory** (decoded float heights in, encoded 16-bit RGB normals out; sobel; "
  "`bumpkit_bench` medians of 5 repetitions, cv = coefficient of variation):")
w("")
w("| Measurement | Median | Ratio |")
w("|---|---:|---|")
kc2, kc1 = kern(size, 2), kern(size, 1)
w(f"| bumpkit kernel, 2 threads | {k2:.0f} Mpix/s ({kc2['median']['real_time']:.1f} ms, cv {cv_pct(kc2):.1f}%) "
  f"| {k2 / mem:.2f}x BM_Memcpy |")
w(f"| bumpkit kernel, 1 thread | {k1:.0f} Mpix/s ({kc1['median']['real_time']:.1f} ms, cv {cv_pct(kc1):.1f}%) "
  f"| {k1 / mem:.2f}x BM_Memcpy; 2 threads = {k2 / k1:.2f}x 1 thread |")
mc = get(f"BM_Memcpy/{size}")
w(f"| BM_Memcpy of the kernel's bytes (copies 10 B/pixel = 4 in + 6 out) | {mem:.0f} Mpix/s ({mem * 10 / 1e3:.1f} GB/s copied, "
  f"cv {cv_pct(mc):.1f}%) | yardstick |")
w(f"| OpenCV {ocv['cv2_version']} `cv2.Sobel` + numpy {ocv['numpy_version']} "
  f"(`cv2.getNumThreads()` = {ocv['cv2_threads']}) | {ocv['mpix_per_s']:.1f} Mpix/s "
  f"({ocv['median_s'] * 1e3:.0f} ms, {ocv['reps']} reps) | bumpkit 2 threads = **{ocv_x:.1f}x** "
  f"(target >= 12x: {'met' if ocv_x >= 12 else 'NOT met'}) |")
w("")
w(f"**End to end** (PNG in, PNG out, zlib level {lvl} for every writer; hyperfine, 1 warm-up + "
  f"{env['BK_RUNS']} runs; peak RSS from GNU time; h.png = `bumpkit synth --pattern noise "
  f"--size {size} --depth 16`, {mb(sizes['h.png'])}, 1 channel):")
w("")
w("| Command | Median s (min–max) | Mpix/s | Peak RSS | Output | bumpkit ÷ this |")
w("|---|---:|---:|---:|---:|---:|")
rows = [
    ("bumpkit-t2", f"`bumpkit from-height h.png -o n.png --compression {lvl} --threads 2`", "n.png"),
    ("bumpkit-t1", f"`bumpkit from-height ... --threads 1`", "n.png"),
    ("bumpkit-z0", f"`bumpkit from-height ... --compression 0` (no deflate)", "n0.png"),
    ("oiio-copy", f"`oiiotool h.png --attrib png:compressionLevel {lvl} -o copy.png` (1 channel)", "copy.png"),
    ("oiio-copy3", f"`oiiotool h.png --ch 0,0,0 --chnames R,G,B --attrib png:compressionLevel {lvl} "
                   f"-o copy3.png` (3 channels, like bumpkit's)", "copy3.png"),
]
for label, text, f in rows:
    w(f"| {text} | {med(label):.2f} ({rng(label)}) | {mpix4k / med(label):.1f} | "
      f"{rss_mb(label) if label in rss else '–'} | {mb(sizes[f])} | "
      f"{'–' if label == 'bumpkit-t2' else f'{bk / med(label):.2f}x'} |")
w("")
w("**Thread scaling** (medians):")
w("")
w("| | 1 thread | 2 threads | speed-up |")
w("|---|---:|---:|---:|")
w(f"| kernel in memory | {k1:.0f} Mpix/s | {k2:.0f} Mpix/s | {k2 / k1:.2f}x |")
w(f"| from-height end to end | {bk1:.2f} s | {bk:.2f} s | {bk1 / bk:.2f}x |")
w("")
w("**Time per pixel** (kernel, 2 threads, sobel, 16-bit out):")
w("")
w("| Size | Median time | ns/pixel | Mpix/s | cv |")
w("|---|---:|---:|---:|---:|")
nsp = {}
for s in (1024, 2048, 4096, 8192):
    e = kern(s, 2)
    nsp[s] = 1e3 / e["median"]["Mpix/s"]
    w(f"| {s}x{s} | {e['median']['real_time']:.2f} ms | {nsp[s]:.2f} | {e['median']['Mpix/s']:.0f} | "
      f"{cv_pct(e):.1f}% |")
spread = max(nsp.values()) / min(nsp.values())
flat = spread <= 1.25
w("")
kernel_s = kern(size, 2)["median"]["real_time"] * 1e-3
deflate = bk - bk0
w(f"Derived: time per pixel is **{'flat' if flat else 'not flat'}** (max/min {spread:.2f}x over 1K–8K; "
  f"flat means <= 1.25x; slowest {max(nsp, key=nsp.get)}, fastest {min(nsp, key=nsp.get)}). "
  f"The kernel is {100 * kernel_s / bk:.1f}% of from-height's end-to-end time; deflate at level {lvl} "
  f"(level {lvl} minus level 0) is {deflate:.2f} s = {100 * deflate / bk:.0f}%. "
  f"OpenCV's result matches bumpkit's n.png to within "
  f"{max(ocv['max_code_diff_rgb'])} of 65535 codes away from the border (`--check`), "
  f"so both do the same work.")
print("\n".join(out))
PYEOF
bench_write_doc from-height
bench_done
