#!/usr/bin/env bash
# The two-rooms probe targets (docs/accuracy.md): the mirror sphere of
# assets/scenes/two-rooms.toml moved through the doorway in STEPS steps, each step's
# environment mapping against the ray-traced truth by `envmap compare` (mean FLIP over
# the reflective objects): the distant environment alone, the probes blended, and each
# probe alone. Then the largest change of the blended error between neighbouring steps
# against the median change (a seam shows as one large jump).
#
#   bash scripts/probe-path.sh [BAKED_SCENE]   # SIZE=1280x720 RAYS=4 STEPS=20 FROM=-1.5 TO=1.5
#
# BAKED_SCENE: a scene written by envmap bake-probes (default: the two rooms baked into
# target/two-rooms-baked at 128² faces, ray traced; BACKEND=gpu bakes them on the GPU).
set -euo pipefail
cd "$(dirname "$0")/.."
SIZE=${SIZE:-1280x720}
RAYS=${RAYS:-4}
STEPS=${STEPS:-20}
FROM=${FROM:--1.5}
TO=${TO:-1.5}
BACKEND=${BACKEND:-cpu}
ENVMAP=${ENVMAP:-target/release/envmap}
[ -x "$ENVMAP" ] || cargo build --release --locked --quiet
scene=${1:-}
if [ -z "$scene" ]; then
    "$ENVMAP" bake-probes assets/scenes/two-rooms.toml --out target/two-rooms-baked --size 128 --rays 2 --backend "$BACKEND" --force
    scene=target/two-rooms-baked/scene.toml
fi
grep -q '^position = \[0.0, 0.5, 0.0\]$' "$scene" || { echo "$scene: no mirror sphere at [0.0, 0.5, 0.0] to move" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
printf '| step | x | distant | probes | probe 1 alone | probe 2 alone |\n|---|---|---|---|---|---|\n'
for i in $(seq 0 $((STEPS - 1))); do
    x=$(awk -v a="$FROM" -v b="$TO" -v i="$i" -v n="$STEPS" 'BEGIN { printf "%.3f", a + (b - a) * i / (n - 1) }')
    step="$(dirname "$scene")/path-step.toml"
    sed "s/^position = \[0.0, 0.5, 0.0\]$/position = [$x, 0.5, 0.0]/" "$scene" > "$step"
    "$ENVMAP" compare --scene "$step" --size "$SIZE" --rays "$RAYS" --out "$work/sheet.png" --force \
        > "$work/out.txt" 2> "$work/err.txt" || { cat "$work/err.txt" >&2; exit 1; }
    rm -f "$step"
    val() { grep "^$1:" "$work/out.txt" | sed 's/.*, \([0-9.]*\) over the reflective objects/\1/'; }
    printf '| %d | %s | %s | %s | %s | %s |\n' "$i" "$x" "$(val distant)" "$(val probes)" "$(val 'probe 1 alone')" "$(val 'probe 2 alone')" | tee -a "$work/table.txt"
done
# The blended column: its worst step, and the changes between neighbours sorted for the median.
awk -F'|' '{ print $5 + 0 }' "$work/table.txt" > "$work/probes.txt"
worst=$(sort -g "$work/probes.txt" | tail -1)
awk 'NR > 1 { d = $1 - p; print (d < 0 ? -d : d) } { p = $1 }' "$work/probes.txt" | sort -g > "$work/changes.txt"
n=$(wc -l < "$work/changes.txt")
median=$(awk -v n="$n" '{ v[NR] = $1 } END { print (n % 2) ? v[(n + 1) / 2] : (v[n / 2] + v[n / 2 + 1]) / 2 }' "$work/changes.txt")
largest=$(tail -1 "$work/changes.txt")
awk -v w="$worst" -v l="$largest" -v m="$median" 'BEGIN {
    printf "\nprobes blended: worst step %.4f; largest change between steps %.4f, median change %.4f (%.1fx)\n", w, l, m, (m > 0 ? l / m : 0) }'
