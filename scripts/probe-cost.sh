#!/usr/bin/env bash
# What reflection probes cost a frame (docs/performance.md): a mirror sphere filling most
# of a 1280x720 frame with no probes, one probe lighting everything, and two probes
# blended on every pixel (the first's influence fades over the whole sphere), each
# `envmap bench`ed at 1x for FRAMES frames, ROUNDS rounds interleaved. The cubes are the
# two rooms' bakes (scripts/probe-path.sh makes them, or it is done here).
#
# PARALLAX=depth searches the probes' lookups by the bakes' distances (the two rooms'
# own) instead of box-projecting them.
#
#   bash scripts/probe-cost.sh        # ROUNDS=3 FRAMES=30 PARALLAX=box ENVMAP=target/release/envmap
set -euo pipefail
cd "$(dirname "$0")/.."
ROUNDS=${ROUNDS:-3}
FRAMES=${FRAMES:-30}
ENVMAP=${ENVMAP:-target/release/envmap}
PARALLAX=${PARALLAX:-box}
[ -x "$ENVMAP" ] || cargo build --release --locked --quiet
baked=target/two-rooms-baked
[ -f "$baked/probe-2.ktx2" ] || "$ENVMAP" bake-probes assets/scenes/two-rooms.toml --out "$baked" --force
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cubes=$(cd "$baked" && pwd)
head='environment = "builtin:sky"
[camera]
distance = 2.4
[[objects]]
shape = "sphere"
f0 = "metal"
'
box="proxy = [[-6.0, -3.0, -6.0], [6.0, 3.0, 6.0]]
parallax = \"$PARALLAX\""
printf '%s' "$head" > "$work/none.toml"
printf '%s\n[[probes]]\nposition = [0.0, 0.0, 0.0]\n%s\ncube = "%s/probe-1.ktx2"\n' "$head" "$box" "$cubes" > "$work/one.toml"
printf '%s\n[[probes]]\nposition = [0.0, 0.0, 0.0]\n%s\ninfluence = [[-1.5, -1.5, -1.5], [1.5, 1.5, 1.5]]\nblend = 1.5\nimportance = 1\ncube = "%s/probe-1.ktx2"\n[[probes]]\nposition = [0.0, 0.0, 0.0]\n%s\ncube = "%s/probe-2.ktx2"\n' \
    "$head" "$box" "$cubes" "$box" "$cubes" > "$work/two.toml"
for r in $(seq 1 "$ROUNDS"); do
    for v in none one two; do
        printf 'round %s, %-4s ' "$r" "$v"
        "$ENVMAP" bench --scene "$work/$v.toml" --frames "$FRAMES" --msaa 1 2>&1 | grep 'frame time'
    done
done
