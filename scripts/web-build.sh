#!/usr/bin/env bash
# Build the browser version of the viewer into one folder (default: dist/):
# index.html, the wasm-bindgen glue (--target web) and the .wasm, run through wasm-opt
# when one is found (on PATH, or from the npm package binaryen in tests/web).
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-dist}"

cargo build --locked --profile web --target wasm32-unknown-unknown -p envmap-viewer --lib
# Cargo puts the output where CARGO_TARGET_DIR says, when it is set.
wasm="${CARGO_TARGET_DIR:-target}/wasm32-unknown-unknown/web/envmap_viewer.wasm"

rm -rf "$out"
mkdir -p "$out"
wasm-bindgen --target web --no-typescript --out-dir "$out" "$wasm"

opt=""
if command -v wasm-opt >/dev/null 2>&1; then
  opt=wasm-opt
elif [ -x tests/web/node_modules/.bin/wasm-opt ]; then
  opt=tests/web/node_modules/.bin/wasm-opt
fi
bg="$out/envmap_viewer_bg.wasm"
if [ -n "$opt" ]; then
  # -O1: measured here, it gzips smaller than -Os (2.7 against 2.8 MiB) and takes one
  # minute instead of seven. The --enable flags are the features rustc's wasm32 target
  # emits by default.
  "$opt" -O1 --enable-bulk-memory --enable-nontrapping-float-to-int --enable-sign-ext \
    --enable-mutable-globals --enable-reference-types --enable-multivalue "$bg" -o "$bg.opt"
  mv "$bg.opt" "$bg"
else
  echo "note: wasm-opt not found; the .wasm is not size-optimised" >&2
fi
cp crates/envmap-viewer/web/index.html "$out/"
# The examples the page's Examples menu fetches (the viewer's app/examples.rs: those it
# marks as shipped; its test checks that each is named here).
for e in cubemaps/Creek cubemaps/SaintLazarusChurch hdri/venice_sunset_1k.hdr \
  gltf/Fox/Fox.glb gltf/BoxTextured/BoxTextured.glb gltf/Box/Box.glb; do
  mkdir -p "$out/examples/$(dirname "$e")"
  cp -r "tests/data/$e" "$out/examples/$e"
done

raw=$(stat -c %s "$bg")
gz=$(gzip -9 -c "$bg" | wc -c)
echo "built $out/: envmap_viewer_bg.wasm is $((raw / 1024)) KiB, $((gz / 1024)) KiB gzipped${opt:+ (after wasm-opt)}"
