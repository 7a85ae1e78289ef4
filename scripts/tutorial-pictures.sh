#!/usr/bin/env bash
# Make the pictures of docs/tutorial.md and docs/gallery.md again: each page's `envmap`
# command lines, run as pasted (in a folder where tests/ and assets/ are the
# repository's), write the pictures the pages show; the viewer's inspector is the ray
# inspector test's screenshot. Run from anywhere; needs a GPU or lavapipe.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
cargo build --release --locked
envmap="$root/target/release/envmap"
for page in tutorial gallery; do
  work=$(mktemp -d)
  ln -s "$root/tests" "$work/tests"
  ln -s "$root/assets" "$work/assets"
  # The lines of the page's sh blocks that start with "envmap", comments cut.
  awk '/^```/ { sh = !sh && $0 == "```sh"; next } sh && /^envmap/ { sub(/  #.*/, ""); print }' \
    "docs/$page.md" | while read -r line; do
    # Only the pictures are wanted: the viewer's lines open a window.
    case "$line" in envmap\ -*|envmap) continue ;; esac
    echo "$line"
    (cd "$work" && "$envmap" ${line#envmap } >/dev/null)
  done
  mkdir -p "docs/$page"
  cp "$work"/*.png "docs/$page/"
  rm -rf "$work"
done
XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-/tmp} cargo test --locked -p envmap-viewer --test inspect -q
cp target/snapshots/viewer-inspect-room.png docs/tutorial/inspector.png
