#!/usr/bin/env bash
# Measures the polar transform (normals -> polar angle codes) against its
# baselines in one run and writes the results into docs/performance.md
# (between the polar markers).
#
#   scripts/bench-polar.sh            measure, print the table, update the doc
#   scripts/bench-polar.sh --no-doc   measure and print only
#
# Environment: BUILD_DIR (default <repo>/build, a Release build of bumpkit
# with tests/bumpkit_bench), REPS (Google Benchmark repetitions, default 5,
# minimum 3). A full run takes about 1.5 minutes on 2 cores.
#
# What is measured, all in one bumpkit_bench run (--benchmark_filter=Polar),
# 4096x4096 float normals in memory, medians of REPS repetitions:
#   - BM_Polar: the conversion to 16-bit codes at 1 and 2 threads, with SIMD
#     (auto) and without; 8-bit codes and float radians at 2 threads
#   - BM_PolarLibmScalar: the plain loop over libm atan2/hypot a technical
#     artist would write (1 thread, 16-bit codes)
#   - BM_PolarMemcpy: memcpy of the bytes the conversion moves (12 B of
#     normals in + 8 B of codes out per texel = 20 B/texel)
#   - BM_PolarInverse: the table decode back to normals (16-bit, 2 threads)
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BENCH_NAME=bench-polar
# shellcheck source=SCRIPTDIR/bench-lib.sh
source "$ROOT/scripts/bench-lib.sh"
REPS=${REPS:-5}

bench_args "$@"
if ! [[ $REPS =~ ^[0-9]+$ ]] || ((REPS < 3)); then die "REPS must be an integer >= 3 (got '$REPS')"; fi

# --- preconditions ----------------------------------------------------------
bench_check_build bumpkit_bench
bench_need_python json statistics -- apt-get install python3
bench_tmp bumpkit-bench-polar
bench_start

# --- measure ----------------------------------------------------------------
FILTER=Polar
log "bumpkit_bench --benchmark_filter=$FILTER ($REPS repetitions)..."
bench_run_gbench "$TMP/bench.json" "$FILTER" "$REPS"
bench_stop

# --- report -----------------------------------------------------------------
bench_provenance src include tests cmake CMakeLists.txt
bench_command REPS=5
export BK_BENCH_CMD BK_REPS=$REPS
BK_BENCH_CMD=$(bench_gbench_cmd "$FILTER" "$REPS")

bench_report <<'PYEOF'
size = 4096
K8, K16, KF = 0, 3, 4  # PolarBits indices (b8, b16, f32)
load_bench("bench.json")

polar = lambda t, simd, bits: f"BM_Polar/{size}/{t}/{simd}/{bits}"
LIBM, MEM, INV = f"BM_PolarLibmScalar/{size}", f"BM_PolarMemcpy/{size}", f"BM_PolarInverse/{size}/2"
libm, mem = mpix(LIBM), mpix(MEM)

out = []
w = out.append
w(f"Measured {env['BK_DATE']} on `nproc` = {env['BK_NPROC']} ({env['BK_CPU']}), "
  f"{env['BK_BUILD_TYPE']} build of {env['BK_COMMIT']}; {size}x{size} float normals in memory "
  f"(`bumpkit synth --pattern noise`, strength 0.2). Command: `{env['BK_COMMAND']}`, which runs "
  f"`{env['BK_BENCH_CMD']}` (run time {env['BK_SECONDS']} s, load average "
  f"{env['BK_LOAD0'].split()[0]} at start and {env['BK_LOAD1']} at the end, CPU steal "
  f"{env['BK_STEAL_PCT']}%). Medians of {env['BK_REPS']} repetitions; cv = coefficient of "
  f"variation of the time.")
w("")
w("| Measurement | Path | Median | cv | ÷ BM_PolarMemcpy | ÷ libm loop |")
w("|---|---|---:|---:|---:|---:|")
rows = [
    (polar(2, 1, K16), "16-bit codes, 2 threads"),
    (polar(1, 1, K16), "16-bit codes, 1 thread"),
    (polar(2, 0, K16), "16-bit codes, 2 threads, SIMD off"),
    (polar(1, 0, K16), "16-bit codes, 1 thread, SIMD off"),
    (polar(2, 1, K8), "8-bit codes, 2 threads"),
    (polar(2, 1, KF), "float radians, 2 threads"),
    (LIBM, "scalar libm loop (`atan2`, `hypot`), 1 thread, 16-bit codes"),
    (MEM, "BM_PolarMemcpy: memcpy of 20 B/texel (12 B normals in + 8 B codes out)"),
    (INV, "BM_PolarInverse: table decode, 16-bit codes -> normals, 2 threads"),
]
for key, text in rows:
    m = mpix(key)
    lab = label(key).split()[-1] if label(key) else ("scalar" if key == LIBM else "–")
    w(f"| {text} | {lab} | {m:.0f} Mpix/s ({ms(key):.1f} ms) | {cv(key):.1f}% | "
      f"{m / mem:.2f}x | {m / libm:.1f}x |")
w("")
p2, p1 = mpix(polar(2, 1, K16)), mpix(polar(1, 1, K16))
p2off, p1off = mpix(polar(2, 0, K16)), mpix(polar(1, 0, K16))
r2 = p2 / mem
if r2 >= 0.8:
    speed = f"**runs near memory speed** ({r2:.2f}x memcpy of its bytes at 2 threads)"
elif r2 >= 0.5:
    speed = (f"**does not quite run at memory speed** ({r2:.2f}x memcpy of its bytes at 2 threads; "
             f"near means >= 0.8x)")
else:
    speed = (f"**is not near memory speed** ({r2:.2f}x memcpy of its bytes at 2 threads; "
             f"near means >= 0.8x): arithmetic, not memory bandwidth, limits it")
inv = mpix(INV)
w(f"Derived: the 16-bit conversion {speed}; it is **{p1 / libm:.1f}x faster than the scalar libm "
  f"loop** on one thread ({p2 / libm:.1f}x with 2 threads). The second thread gives "
  f"{p2 / p1:.2f}x; SIMD gives {p1 / p1off:.2f}x on 1 thread and {p2 / p2off:.2f}x on 2. "
  f"8-bit codes run at {mpix(polar(2, 1, K8)) / p2:.2f}x and float radians at "
  f"{mpix(polar(2, 1, KF)) / p2:.2f}x the 16-bit speed (every layout stores 8 B/texel in "
  f"memory: codes are held as floats). The table decode runs at {inv:.0f} Mpix/s = "
  f"{inv / mem:.2f}x memcpy and {inv / p2:.2f}x the forward conversion.")
caution(w, {key: cv(key) for key, _ in rows})
print("\n".join(out))
PYEOF
bench_write_doc polar
bench_done
