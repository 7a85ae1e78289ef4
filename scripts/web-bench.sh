#!/usr/bin/env bash
# The browser benchmark (issue 15): envmap's viewer page on WebGPU and on WebGL2 against the
# same scene in three.js, in one headless Chromium (SwiftShader here), interleaved rounds.
# Builds the browser version (scripts/web-build.sh) unless SKIP_BUILD=1, writes the sky's
# faces for three.js with `envmap convert builtin:sky --for threejs`, and runs
# tests/web/bench.mjs. Settings: ROUNDS, FRAMES, WARMUP, RAF, SIZE, VARIANTS, THREE_VARIANTS, ONLY, EMPTY,
# PASSES
# (see bench.mjs).
# Results: the table on standard output, and target/web-bench.json.
set -euo pipefail
cd "$(dirname "$0")/.."
[ -d tests/web/node_modules ] || (cd tests/web && npm ci --no-audit --no-fund)
[ "${SKIP_BUILD:-}" = 1 ] || bash scripts/web-build.sh dist
sky=target/web-bench-sky
if [ ! -f "$sky/px.png" ]; then
  cargo run --quiet --locked --bin envmap -- convert builtin:sky --out "$sky" --for threejs --force
fi
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
node tests/web/bench.mjs dist "$sky" target/web-bench.json
