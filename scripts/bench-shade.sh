#!/usr/bin/env bash
# Measures `bumpkit shade` rendering (every method and scene) against a numpy
# Blinn-Phong baseline in one run and writes the results into
# docs/performance.md (between the shade markers).
#
#   scripts/bench-shade.sh            measure, print the tables, update the doc
#   scripts/bench-shade.sh --no-doc   measure and print only
#
# Environment: BUILD_DIR (default <repo>/build, a Release build of bumpkit
# with tests/bumpkit_bench and cli/bumpkit), REPS (Google Benchmark
# repetitions, default 3, 3 to 9), NP_REPS (numpy timed repetitions, default
# 7). Needs /usr/bin/python3 with numpy and cv2 (`scripts/install-deps.sh
# --bench`). A full run takes about 3 minutes on 2 cores.
#
# What is measured (medians throughout):
#   1. render() of a PreparedShade, in memory, linear float RGB out, 2 threads:
#      one bumpkit_bench run (--benchmark_filter=Shade) of every method
#      (reference where present, tbn, polar, polar-lut with a linear 4096
#      table) on 5 scenes: plane + directional light at 4096x4096, plane +
#      point, sphere + directional, sphere + point and plane + directional
#      diffuse-only at 2048x2048; polar-lut table sizes and lookups; SIMD off
#      at 1 thread; BM_ShadePrepare (the per-image preparation)
#   2. a memory yardstick right after it: BM_PolarMemcpy (memcpy of 20 B per
#      texel at 4096x4096, --benchmark_filter=^BM_PolarMemcpy/)
#   3. scripts/numpy_shade_baseline.py on the same 4096x4096 float normals
#      (synth noise -> from-height --strength 0.2 -> EXR), checked against
#      `bumpkit shade --method tbn` of that map (same scene as plane-dir), and
#      on gentle random normals: numpy slows down where the specular power is
#      a subnormal float, which the steep benchmark map has on many pixels
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BENCH_NAME=bench-shade
# shellcheck source=SCRIPTDIR/bench-lib.sh
source "$ROOT/scripts/bench-lib.sh"
REPS=${REPS:-3}
NP_REPS=${NP_REPS:-7}
SIZE=4096

bench_args "$@"
if ! [[ $REPS =~ ^[0-9]+$ ]] || ((REPS < 3 || REPS > 9)); then
  die "REPS must be an integer from 3 to 9 (got '$REPS')"
fi
if ! [[ $NP_REPS =~ ^[0-9]+$ ]] || ((NP_REPS < 3)); then die "NP_REPS must be an integer >= 3"; fi

# --- preconditions ----------------------------------------------------------
bench_check_build bumpkit_bench bumpkit_cli
bench_need_python cv2 numpy -- run scripts/install-deps.sh --bench
bench_tmp bumpkit-bench-shade
cd "$TMP"
bench_start

# --- 1 + 2: render in memory, memory yardstick ------------------------------
FILTER=Shade
log "bumpkit_bench --benchmark_filter=$FILTER ($REPS repetitions)..."
bench_run_gbench "$TMP/bench.json" "$FILTER" "$REPS"
log "memory yardstick: BM_PolarMemcpy ($REPS repetitions)..."
bench_run_gbench "$TMP/memcpy.json" '^BM_PolarMemcpy/' "$REPS"

# --- 3: numpy baseline on the same normals, checked against bumpkit ---------
log "normals: synth noise ${SIZE}x${SIZE} -> from-height --strength 0.2 -> float EXR..."
"$BUMPKIT" synth --pattern noise --size "$SIZE" --depth 16 -q -o h.png
"$BUMPKIT" from-height h.png --strength 0.2 --depth float -q -o n.exr
"$BUMPKIT" shade n.exr --geometry plane --method tbn --depth float -q -o s.exr
log "numpy baseline: $NP_REPS repetitions after a warm-up..."
"$PY" "$ROOT/scripts/numpy_shade_baseline.py" --input n.exr --reps "$NP_REPS" --check s.exr \
  --json >"$TMP/numpy.json"
log "numpy baseline on gentle random normals (its best case): $NP_REPS repetitions..."
"$PY" "$ROOT/scripts/numpy_shade_baseline.py" --size "$SIZE" --reps "$NP_REPS" \
  --json >"$TMP/numpy_random.json"

bench_stop

# --- report -----------------------------------------------------------------
bench_provenance src include cli tests cmake CMakeLists.txt
bench_command REPS=3 NP_REPS=7
export BK_BENCH_CMD BK_REPS=$REPS BK_SIZE=$SIZE
BK_BENCH_CMD=$(bench_gbench_cmd "$FILTER" "$REPS")

bench_report <<'PYEOF'
size = int(env["BK_SIZE"])
load_bench("bench.json", "memcpy.json")

REF, TBN, POLAR, LUT = 0, 1, 2, 3
NAMES = {REF: "reference", TBN: "tbn", POLAR: "polar", LUT: "polar-lut"}
SCENES = [(0, "plane-dir", size), (1, "plane-point", 2048), (2, "sphere-dir", 2048),
          (3, "sphere-point", 2048), (4, "plane-dir-diffuse", 2048)]
# Args: map size, scene, method, threads, lut size, interp (1 linear), simd (1 auto).
def shade(sz, scene, method, threads=2, k=4096, interp=1, simd=1):
    return f"BM_Shade/{sz}/{scene}/{method}/{threads}/{k}/{interp}/{simd}"
mem_key = f"BM_PolarMemcpy/{size}"
mem_gbs = mpix(mem_key) * 40 / 1e3  # 20 B read + 20 B written per texel
np_ = json.load(open(f"{tmp}/numpy.json"))

out = []
w = out.append
w(f"Measured {env['BK_DATE']} on `nproc` = {env['BK_NPROC']} ({env['BK_CPU']}), "
  f"{env['BK_BUILD_TYPE']} build of {env['BK_COMMIT']}. Command: `{env['BK_COMMAND']}`, which runs "
  f"`{env['BK_BENCH_CMD']}` for every table below except the last (run time {env['BK_SECONDS']} s, "
  f"load average {env['BK_LOAD0'].split()[0]} at start and {env['BK_LOAD1']} at the end, CPU steal "
  f"{env['BK_STEAL_PCT']}%). Medians of {env['BK_REPS']} repetitions (the float64 reference: "
  f"1 iteration each); cv = coefficient of variation of the time. Normals: `bumpkit synth "
  f"--pattern noise`, strength 0.2; output linear float RGB in memory; view +Z, ortho; "
  f"Blinn-Phong kd 0.7, ks 0.25, n 64 (`plane-dir-diffuse`: ks 0).")
w("")
w("**Render throughput per scene and method** (Mpix/s of output, 2 threads, polar-lut with a "
  "linear 4096-entry table; in brackets: speed relative to tbn in the same scene; the fastest "
  "in bold):")
w("")
w("| Scene | Map / output | reference | tbn | polar | polar-lut | largest cv |")
w("|---|---|---:|---:|---:|---:|---:|")
fastest = {}
for sid, name, sz in SCENES:
    methods = [REF, TBN, POLAR, LUT] if sid == 0 else [TBN, POLAR, LUT]
    vals = {m: mpix(shade(sz, sid, m)) for m in methods}
    best = max((m for m in methods if m != REF), key=lambda m: vals[m])
    fastest[name] = (best, vals)
    tbn = vals[TBN]
    cells = []
    for m in (REF, TBN, POLAR, LUT):
        if m not in vals:
            cells.append("–")
            continue
        v = f"{vals[m]:.0f}" if vals[m] >= 10 else f"{vals[m]:.2f}"
        v = f"**{v}**" if m == best else v
        cells.append(f"{v} ({vals[m] / tbn:.2f}x)" if m != TBN else v)
    worst_cv = max(cv(shade(sz, sid, m)) for m in methods if m != REF)
    w(f"| {name} | {sz}² | {' | '.join(cells)} | {worst_cv:.1f}% |")
w("")

w("**polar-lut table size and lookup** (plane-dir, 4096², 2 threads; table = K + 1 floats "
  "each of sin and cos):")
w("")
w("| K | Table | Lookup | Mpix/s | cv | vs tbn | vs K=4096 linear |")
w("|---:|---:|---|---:|---:|---:|---:|")
tbn0, lut0 = mpix(shade(size, 0, TBN)), mpix(shade(size, 0, LUT))
for k, interp in ((256, 0), (256, 1), (4096, 1), (65536, 0), (65536, 1)):
    key = shade(size, 0, LUT, 2, k, interp)
    kb = (k + 1) * 8 / 1024
    w(f"| {k} | {kb:.0f} KiB | {'linear' if interp else 'nearest'} | {mpix(key):.0f} | "
      f"{cv(key):.1f}% | {mpix(key) / tbn0:.2f}x | {mpix(key) / lut0:.2f}x |")
w("")

w("**SIMD** (plane-dir, 4096², 1 thread):")
w("")
w("| Method | AVX2 (auto) | SIMD off | SIMD speed-up | 2 threads ÷ 1 (AVX2) |")
w("|---|---:|---:|---:|---:|")
for m in (TBN, LUT):
    on, off = shade(size, 0, m, 1, 4096, 1, 1), shade(size, 0, m, 1, 4096, 1, 0)
    path = label(on).split()[-1]
    w(f"| {NAMES[m]} | {mpix(on):.0f} Mpix/s ({path}) | {mpix(off):.0f} Mpix/s "
      f"({label(off).split()[-1]}) | {mpix(on) / mpix(off):.2f}x | "
      f"{mpix(shade(size, 0, m)) / mpix(on):.2f}x |")
w("")

w("**Per-image preparation** (`BM_ShadePrepare`, 2048² map, default threads: plan, map "
  "converted to what the method reads, geometry buffer, table), next to one render of the "
  "same scene:")
w("")
w("| Scene | Method | prepare | render (2 threads) | prepare ÷ render |")
w("|---|---|---:|---:|---:|")
for sid, name in ((0, "plane-dir"), (2, "sphere-dir")):
    for m in (TBN, LUT):
        key = f"BM_ShadePrepare/2048/{sid}/{m}"
        rk = shade(2048, sid, m) if sid != 0 else None
        if rk:
            w(f"| {name} | {NAMES[m]} | {ms(key):.1f} ms | {ms(rk):.1f} ms | {ms(key) / ms(rk):.1f}x |")
        else:
            # plane-dir renders are measured at 4096^2: scale to 2048^2 by pixels.
            r = ms(shade(size, 0, m)) * (2048 / size) ** 2
            w(f"| {name} | {NAMES[m]} | {ms(key):.1f} ms | ~{r:.1f} ms (4096² ÷ 4) | "
              f"{ms(key) / r:.1f}x |")
w("")

npr = json.load(open(f"{tmp}/numpy_random.json"))
same, best = np_["mpix_per_s"], npr["mpix_per_s"]
w(f"**Against numpy** (`scripts/numpy_shade_baseline.py`: normalize, n.L, max(0, n.H)^64, "
  f"ambient + kd d + ks s, float32, numpy {np_['numpy_version']}, single-threaded, in memory, "
  f"{np_['reps']} runs after a warm-up; plane-dir's scene). numpy's time depends on the map: "
  f"where max(0, n.H)^64 is a subnormal float32, powf and the arithmetic after it take a slow "
  f"path. The benchmark map is steep (strength 0.2), so numpy is also timed on gentle random "
  f"normals without subnormals, its best case:")
w("")
w("| | Median | Mpix/s | ÷ numpy, same map | ÷ numpy, best case |")
w("|---|---:|---:|---:|---:|")
rng = lambda r: f"{r['median_s'] * 1e3:.0f} ms ({r['min_s'] * 1e3:.0f}–{r['max_s'] * 1e3:.0f})"
w(f"| numpy, the benchmark's {np_['width']}² map (specular subnormal on "
  f"{100 * np_['subnormal_fraction']:.0f}% of the pixels) | {rng(np_)} | {same:.1f} | – | – |")
w(f"| numpy, {npr['input']} (subnormal on {100 * npr['subnormal_fraction']:.0f}%) | {rng(npr)} | "
  f"{best:.1f} | – | – |")
for m, v in ((TBN, tbn0), (LUT, lut0)):
    w(f"| bumpkit {NAMES[m]}, plane-dir (the benchmark's map), 2 threads | "
      f"{ms(shade(size, 0, m)):.1f} ms | {v:.0f} | {v / same:.1f}x | **{v / best:.1f}x** |")
w("")
verdict = lambda x: "met" if x >= 30 else "NOT met"
w(f"Target >= 30x numpy: against numpy on the same map (30x = {30 * same:.0f} Mpix/s) tbn is "
  f"**{verdict(tbn0 / same)}** ({tbn0 / same:.1f}x) and polar-lut **{verdict(lut0 / same)}** "
  f"({lut0 / same:.1f}x); against numpy's best case (30x = {30 * best:.0f} Mpix/s) tbn is "
  f"**{verdict(tbn0 / best)}** ({tbn0 / best:.1f}x) and polar-lut **{verdict(lut0 / best)}** "
  f"({lut0 / best:.1f}x). numpy runs on one core, bumpkit on both. numpy's image matches `bumpkit shade n.exr --method tbn --depth float` "
  f"within {np_['max_level_diff']:.4f} levels of linear x255, so both do the same work.")
w("")
w("Accuracy is not measured here: it is a unit test, tests/unit/test_shade.cpp "
  "`EveryMethodMatchesTheReferenceOnEveryScene` (24 scenes, 2 maps; tbn and polar within 0.01, "
  "polar-lut within 0.1 levels of linear x255 of the float64 reference).")
w("")

# Derived, from the numbers above.
parts = []
for sid, name, sz in SCENES:
    best, vals = fastest[name]
    parts.append(f"{name} {NAMES[best]} (polar {vals[POLAR] / vals[TBN]:.2f}x, polar-lut "
                 f"{vals[LUT] / vals[TBN]:.2f}x tbn)")
gbs = lambda m, bytes_in: mpix(shade(size, 0, m)) * (bytes_in + 12) / 1e3
w(f"Derived: fastest per scene: {'; '.join(parts)}. Memory traffic on plane-dir (bytes read + "
  f"written, texel data in + 12 B RGB float out): tbn {gbs(TBN, 12):.1f} GB/s (12 B in), polar "
  f"{gbs(POLAR, 8):.1f} GB/s and polar-lut {gbs(LUT, 8):.1f} GB/s (8 B in), against "
  f"{mem_gbs:.1f} GB/s for memcpy (`{mem_key}`, {mpix(mem_key):.0f} Mpix/s of 20 B, cv "
  f"{cv(mem_key):.1f}%) right after: tbn reaches {100 * gbs(TBN, 12) / mem_gbs:.0f}% of it.")
# Every timing but the float64 reference's (1 iteration per repetition).
caution(w, {k: cv(k) for k in bench if k != shade(size, 0, REF)})
print("\n".join(out))
PYEOF
bench_write_doc shade
bench_done
