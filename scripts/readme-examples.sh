#!/usr/bin/env bash
# Runs every `bumpkit ...` command of README.md's code blocks, in order, in a
# temporary folder, and fails on the first one that does not exit 0.
#
#   scripts/readme-examples.sh BUMPKIT_BINARY [README] [TESTDATA_DIR]
#
# The folder starts with testdata/ (a link to the real texture set) and the
# files the examples name as if the user had them (h.png, n.png, rock_n.png,
# assets/ ...), made with bumpkit itself from testdata; files an earlier
# example writes (planks_polar.png ...) are read by later ones, as a reader
# following the README would. The `bumpkit bench` sweeps take from 15 s to
# a minute each: they get --help appended (every option is still parsed)
# unless READMEEX_FULL=1; `bench --extremes` runs as written.
set -euo pipefail

bin=$(realpath "$1")
here=$(cd "$(dirname "$0")/.." && pwd)
readme=$(realpath "${2:-$here/README.md}")
testdata=$(realpath "${3:-$here/testdata}")

work=$(mktemp -d "${TMPDIR:-/tmp}/bumpkit-readme.XXXXXX")
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/bin"
ln -s "$bin" "$work/bin/bumpkit"
export PATH="$work/bin:$PATH"
cd "$work"
ln -s "$testdata" testdata

# --- the files the examples assume the user has --------------------------------
q=(-q)
bumpkit synth --pattern bumps --size 128 -o h.png "${q[@]}"
bumpkit synth --pattern bumps --size 128 --depth 16 -o h16.png "${q[@]}"
bumpkit synth --pattern noise --size 128 -o h.tif "${q[@]}"
bumpkit synth --pattern dome --size 128 -o rock_h.png "${q[@]}"
cp testdata/rock_formation_hm.png rock.png
bumpkit from-height h.png -o n.png "${q[@]}"
bumpkit from-height h.png -o n16.png --depth 16 "${q[@]}"
bumpkit from-height testdata/rock_formation_hm.png -o rock_n.png "${q[@]}"
bumpkit synth --pattern noise --size 128 then from-height -o cracks_n.png "${q[@]}"
bumpkit convert n.png -o bc5_xy.png --to rg "${q[@]}"
cp testdata/wooden_planks_albedo.png albedo.png
cp testdata/wooden_planks_gloss.png gloss.png
cp n.png my_normals.png
cp n.png ours.png
cp n.png theirs.png
cp n.png a.png
cp n16.png b.png
bumpkit from-height h.png --depth 16 -o golden_n.png "${q[@]}"
mkdir -p assets/sub
cp h.png assets/a_h.png
cp h16.png assets/sub/b_h.png
printf '%s\t%s\n' h.png manifest_out/h_preview.png >list.txt

# --- the commands, in README order ---------------------------------------------
# Indented code lines that start with `bumpkit `, continuation lines joined.
mapfile -t commands < <(awk '
    /^    / { line = substr($0, 5)
              if (pending != "") { pending = pending "\n" line }
              else if (line ~ /^bumpkit /) { pending = line }
              else next
              if (pending ~ /\\$/) next
              print pending; pending = ""; next }
    { pending = "" }' "$readme" | tr '\n' '\r' | sed 's/\\\r/ /g' | tr '\r' '\n')

ran=0
for cmd in "${commands[@]}"; do
    [[ -z "$cmd" ]] && continue
    line="$cmd"
    if [[ "${READMEEX_FULL:-0}" != 1 && "$line" =~ ^bumpkit\ bench\  && "$line" != *--extremes* ]]; then
        line="${line%%#*} --help"
    fi
    # golden.png for `compare preview.png golden.png`: the preview itself.
    if [[ "$line" == *" golden.png "* && ! -e golden.png && -e preview.png ]]; then
        cp preview.png golden.png
    fi
    rc=0
    t0=$(date +%s%N)
    out=$(bash -o pipefail -c "$line" 2>&1 </dev/null) || rc=$?
    ms=$((($(date +%s%N) - t0) / 1000000))
    ((ms < 2000)) || echo "slow README example (${ms} ms): $cmd"
    if ((rc != 0)); then
        echo "README example failed (exit $rc): $cmd" >&2
        echo "$out" | tail -5 >&2
        exit 1
    fi
    ran=$((ran + 1))
done
if ((ran < 40)); then
    echo "only $ran README examples found: the extraction is broken" >&2
    exit 1
fi
echo "ran $ran README examples"
