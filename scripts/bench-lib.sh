# shellcheck shell=bash
# What scripts/bench-from-height.sh, bench-polar.sh and bench-shade.sh share:
# options, build checks, load and CPU-steal bookkeeping, provenance, the
# Python helpers their reports use, and the rewrite of their section of
# docs/performance.md. Sourced, not run. The sourcing script sets ROOT (the
# repository root) and BENCH_NAME (its name without .sh, for messages and the
# recorded command), sources this file, then calls in order:
#
#   bench_args "$@"                       --no-doc, --help
#   bench_check_build [--whole-build] TARGET...   Release, up to date
#   bench_need_python MODULE... -- HINT   /usr/bin/python3 imports them
#   bench_tmp PREFIX                      $TMP, removed on exit
#   bench_start / bench_stop              around the measurement
#   bench_provenance PATH...              date, CPU, commit (+ uncommitted PATHs)
#   bench_command VAR=DEFAULT...          the command line to record
#   bench_report <<'PYEOF' ... PYEOF      Python report -> $TMP/report.md
#   bench_write_doc SECTION               print it, update the doc
#   bench_done

BUILD=${BUILD_DIR:-$ROOT/build}
# Absolute, so that the binaries still run after a script cd's to $TMP and the
# recorded command can name the build relative to the repository root.
if [[ -d $BUILD ]]; then BUILD=$(cd "$BUILD" && pwd); fi
BUMPKIT=$BUILD/cli/bumpkit
BENCH=$BUILD/tests/bumpkit_bench
PY=/usr/bin/python3 # Debian's python: has cv2 and numpy (a pyenv python3 may not)
DOC=$ROOT/docs/performance.md
WRITE_DOC=1

die() {
  echo "$BENCH_NAME: error: $*" >&2
  exit 1
}
log() { echo "$BENCH_NAME: $*" >&2; }

bench_args() {
  BENCH_ARGS="$*"
  local arg
  for arg in "$@"; do
    case $arg in
    --no-doc) WRITE_DOC=0 ;;
    -h | --help)
      # The sourcing script's header comment, up to its `set -euo` line.
      sed -n '2,/^set -euo/p' "${BASH_SOURCE[-1]}" | sed '$d; s/^# \{0,1\}//'
      exit 0
      ;;
    *) die "unknown argument '$arg' (try --help)" ;;
    esac
  done
}

# bench_check_build [--whole-build] TARGET...: $BUILD is a configured build
# whose TARGETs (bumpkit_bench, bumpkit_cli) exist and are up to date; sets
# BUILD_TYPE and SRC (the sources it was configured from: provenance). Only
# the TARGETs are checked for staleness, so a build dir with other targets
# unbuilt is fine; --whole-build checks (and names in hints) the whole build.
bench_check_build() {
  local whole=0 t
  if [[ ${1:-} == --whole-build ]]; then
    whole=1
    shift
  fi
  local targets=("$@") build_cmd="cmake --build $BUILD"
  ((whole)) || build_cmd+=" --target ${targets[*]}"
  [[ -f $BUILD/CMakeCache.txt ]] ||
    die "no build in $BUILD. Build first (or set BUILD_DIR):
  cmake -S $ROOT -B $BUILD -G Ninja -DCMAKE_BUILD_TYPE=Release && $build_cmd"
  for t in "${targets[@]}"; do
    case $t in
    bumpkit_bench) [[ -x $BENCH ]] ||
      die "$BENCH is missing (needs libbenchmark-dev at configure time): run ${build_cmd/%--target*/--target bumpkit_bench}" ;;
    bumpkit_cli) [[ -x $BUMPKIT ]] || die "$BUMPKIT is missing: run ${build_cmd/%--target*/--target bumpkit_cli}" ;;
    *) die "bench_check_build: unknown target '$t'" ;;
    esac
  done
  BUILD_TYPE=$(sed -n 's/^CMAKE_BUILD_TYPE:[A-Z]*=//p' "$BUILD/CMakeCache.txt")
  SRC=$(sed -n 's/^CMAKE_HOME_DIRECTORY:INTERNAL=//p' "$BUILD/CMakeCache.txt")
  SRC=${SRC:-$ROOT}
  [[ $BUILD_TYPE == Release ]] ||
    log "WARNING: $BUILD is a '${BUILD_TYPE:-no type}' build; published figures should come from Release"
  # Stale: a binary this script runs is older than its sources.
  if grep -q '^CMAKE_GENERATOR:INTERNAL=Ninja' "$BUILD/CMakeCache.txt"; then
    local stale
    if ((whole)); then
      stale=$(cmake --build "$BUILD" -- -n 2>/dev/null | grep -c '^\[' || true)
    else
      stale=$(cmake --build "$BUILD" --target "${targets[@]}" -- -n 2>/dev/null | grep -c '^\[' || true)
    fi
    ((stale == 0)) || die "$BUILD is out of date ($stale build steps pending): run $build_cmd"
  else
    log "WARNING: not a Ninja build, cannot check that $BUILD is up to date"
  fi
}

# bench_need_python MODULE... -- HINT
bench_need_python() {
  local mods=()
  while (($#)) && [[ $1 != -- ]]; do
    mods+=("$1")
    shift
  done
  shift || true
  local hint=$* IFS=,
  "$PY" -c "import ${mods[*]}" 2>/dev/null || die "$PY cannot import ${mods[*]}: $hint"
}

bench_tmp() {
  TMP=$(mktemp -d "${TMPDIR:-/tmp}/$1.XXXXXX")
  trap 'rm -rf "$TMP"' EXIT
  trap 'exit 130' INT TERM
}

_bench_cpu_stat() { awk '/^cpu /{t=0; for(i=2;i<=NF;i++) t+=$i; print t, $9}' /proc/stat; }

bench_start() {
  read -r _BENCH_T0 _BENCH_S0 < <(_bench_cpu_stat)
  START=$(date +%s)
  LOAD0=$(cut -d' ' -f1-3 /proc/loadavg)
  if awk -v n="$(nproc)" '{exit !($1 > n / 2)}' /proc/loadavg; then
    log "WARNING: load average ${LOAD0%% *} on $(nproc) cores: other work is running, figures will be noisy"
  fi
}

# Exports BK_STEAL_PCT, BK_SECONDS, BK_LOAD0, BK_LOAD1 for the report.
bench_stop() {
  local t1 s1
  read -r t1 s1 < <(_bench_cpu_stat)
  export BK_STEAL_PCT BK_SECONDS BK_LOAD0 BK_LOAD1
  BK_STEAL_PCT=$(awk -v a="$_BENCH_S0" -v b="$s1" -v c="$_BENCH_T0" -v d="$t1" 'BEGIN{printf "%.1f", 100*(b-a)/(d-c)}')
  BK_SECONDS=$(($(date +%s) - START))
  BK_LOAD0=$LOAD0
  BK_LOAD1=$(cut -d' ' -f1 /proc/loadavg)
  if awk -v n="$(nproc)" '{exit !($1 > 1.5 * n)}' /proc/loadavg; then
    log "WARNING: load average $BK_LOAD1 on $(nproc) cores at the end (ours: up to $(nproc)): figures are noisy"
  fi
}

# bench_provenance PATH...: exports BK_DATE, BK_NPROC, BK_CPU, BK_BUILD_TYPE and
# BK_COMMIT (the build's commit, "+ uncommitted source changes" if any of the
# PATHs, relative to $SRC, differ from it).
bench_provenance() {
  export BK_DATE BK_NPROC BK_CPU BK_BUILD_TYPE BK_COMMIT
  BK_DATE=$(date -u '+%Y-%m-%d %H:%M UTC')
  BK_NPROC=$(nproc)
  BK_CPU=$(lscpu | sed -n 's/^Model name: *//p' | head -n1)
  BK_BUILD_TYPE=$BUILD_TYPE
  BK_COMMIT=$(git -C "$SRC" rev-parse --short HEAD 2>/dev/null || echo "unknown commit")
  if [[ -n $(git -C "$SRC" status --porcelain -- "$@" 2>/dev/null) ]]; then
    BK_COMMIT="$BK_COMMIT + uncommitted source changes"
  fi
}

# bench_command VAR=DEFAULT...: exports BK_COMMAND, the command line a reader
# pastes at the repository root to repeat this run: the script and its
# arguments, preceded by every VAR that differs from its DEFAULT and by
# BUILD_DIR unless it is <repo>/build (relative to the root when inside it).
bench_command() {
  local cmd="scripts/$BENCH_NAME.sh${BENCH_ARGS:+ $BENCH_ARGS}" spec var
  for spec in "$@"; do
    var=${spec%%=*}
    if [[ ${!var} != "${spec#*=}" ]]; then cmd="$var=${!var} $cmd"; fi
  done
  if [[ $BUILD != "$ROOT/build" ]]; then
    local b=$BUILD
    if [[ $b == "$ROOT"/* ]]; then b=${b#"$ROOT"/}; fi
    cmd="BUILD_DIR=$(printf '%q' "$b") $cmd"
  fi
  export BK_COMMAND=$cmd
}

# bench_run_gbench OUT.json FILTER REPS: one bumpkit_bench run, aggregates only.
# Random interleaving: repetitions of all benchmarks run in random order, so a
# burst of load from other work spreads over every row instead of one.
bench_run_gbench() {
  "$BENCH" --benchmark_filter="$2" --benchmark_repetitions="$3" \
    --benchmark_enable_random_interleaving=true --benchmark_report_aggregates_only=true \
    --benchmark_out="$1" --benchmark_out_format=json >"$1.txt" 2>&1 ||
    {
      cat "$1.txt" >&2
      die "bumpkit_bench --benchmark_filter=$2 failed"
    }
}
# The command line bench_run_gbench runs, as the reports quote it.
bench_gbench_cmd() {
  echo "bumpkit_bench --benchmark_filter=$1 --benchmark_repetitions=$2 --benchmark_enable_random_interleaving=true --benchmark_report_aggregates_only=true --benchmark_out_format=json"
}

# bench_report < PROGRAM: runs the Python PROGRAM (on stdin) with argv[1] =
# $TMP after the helpers below, and writes its output to $TMP/report.md.
# Helpers: env (os.environ), tmp, load_bench(*files) fills `bench` with the
# Google Benchmark median and cv aggregates keyed by name and args (without
# the fixed suffixes min_warmup_time, real_time, iterations); get(key),
# mpix(key), ms(key), cv(key) (of the time, in %), label(key); caution(w,
# cvs) appends a warning when the machine was busy or the timings noisy.
bench_report() {
  { printf '%s\n' "$_BENCH_PY_HELPERS"; cat; } | BK_NAME=$BENCH_NAME "$PY" - "$TMP" >"$TMP/report.md"
}
IFS= read -r -d '' _BENCH_PY_HELPERS <<'PYEOF' || true
import json, os, re, sys

tmp = sys.argv[1]
env = os.environ
bench = {}

def load_bench(*files):
    for f in files:
        for b in json.load(open(f"{tmp}/{f}"))["benchmarks"]:
            if b.get("run_type") != "aggregate" or b.get("aggregate_name") not in ("median", "cv"):
                continue
            if b.get("error_occurred"):
                sys.exit(f"{env['BK_NAME']}: {b['run_name']} failed: {b.get('error_message')}")
            key = re.sub(r"/(min_warmup_time:[^/]*|real_time|iterations:\d+)", "", b["run_name"])
            bench.setdefault(key, {})[b["aggregate_name"]] = b

def get(key):
    if key not in bench:
        sys.exit(f"{env['BK_NAME']}: {key} missing from the run (have: {', '.join(sorted(bench))})")
    return bench[key]
def mpix(key): return get(key)["median"]["Mpix/s"]
def ms(key): return get(key)["median"]["real_time"]
def cv(key): return 100 * get(key)["cv"]["real_time"]
def label(key): return get(key)["median"].get("label", "")

def caution(w, cvs=None):
    # Busy: load before we start above half the cores, or at the end (which
    # includes this run's own threads) above 1.5 times the cores. Noisy: the
    # load average is a 1-minute mean and misses short bursts of other work
    # (a build, a test run), which show as a large cv: above CV_NOISY % in any
    # of cvs (benchmark -> cv of its time, in %).
    ncpu, l0, l1 = int(env["BK_NPROC"]), float(env["BK_LOAD0"].split()[0]), float(env["BK_LOAD1"])
    busy = l0 > ncpu / 2 or l1 > 1.5 * ncpu
    worst = max(cvs.items(), key=lambda kv: kv[1]) if cvs else None
    noisy = worst is not None and worst[1] > CV_NOISY
    if not (busy or noisy):
        return
    w("")
    if busy:
        why = (f"load average {l0:.2f} at start and {l1:.2f} at the end on {ncpu} cores "
               f"(this run's own threads add up to {ncpu})")
        if noisy:
            why += f", and the largest cv is {worst[1]:.1f}% (`{worst[0]}`)"
    else:
        why = (f"the largest cv is {worst[1]:.1f}% (`{worst[0]}`) although the load average looked "
               f"quiet ({l0:.2f} at start and {l1:.2f} at the end on {ncpu} cores; it is a 1-minute "
               f"mean and misses short bursts)")
    w(f"**Caution:** {why}: other work shared the CPUs and memory, so absolute figures, thread "
      f"scaling and cv are unreliable; ratios between rows are less affected, but the benchmarks "
      f"did not run at the same time.")
CV_NOISY = 10.0
PYEOF

# bench_write_doc SECTION: prints $TMP/report.md and, unless --no-doc, puts it
# into docs/performance.md between <!-- SECTION:begin --> and
# <!-- SECTION:end --> (appending a "## SECTION" with the markers if absent).
bench_write_doc() {
  cat "$TMP/report.md"
  ((WRITE_DOC)) || return 0
  "$PY" - "$DOC" "$TMP/report.md" "$1" "$BENCH_NAME" <<'PYEOF'
import os, re, sys
doc, report, section, script = sys.argv[1], open(sys.argv[2]).read().rstrip("\n"), sys.argv[3], sys.argv[4]
begin, end = f"<!-- {section}:begin -->", f"<!-- {section}:end -->"
block = f"{begin}\n{report}\n{end}"
text = open(doc).read() if os.path.exists(doc) else "# Performance\n"
if begin in text and end in text:
    text = re.sub(re.escape(begin) + r".*?" + re.escape(end), lambda m: block, text, count=1,
                  flags=re.S)
else:
    text = text.rstrip("\n") + f"\n\n## {section}\n\nRegenerate with `scripts/{script}.sh`.\n\n" \
           + block + "\n"
open(doc, "w").write(text)
PYEOF
  log "updated ${DOC#"$ROOT"/}"
}

bench_done() { log "done in $(($(date +%s) - START)) s"; }
