#!/usr/bin/env bash
# The one test command: installs what the tests need, then runs every check.
# Used as-is by CI (.ci/run) and by developers: `bash scripts/test.sh`.
set -euo pipefail
cd "$(dirname "$0")/.."
# A clean CI build gains nothing from incremental state, which takes gigabytes.
if [ -n "${CI:-}" ]; then
  export CARGO_INCREMENTAL=0
fi

log() {
  printf '\n==> %s\n' "$*"
  # Disk is the scarcest thing on a CI machine (a run once died of it): say where it goes.
  printf '    (disk free: %s; target/: %s)\n' \
    "$(df -h --output=avail . 2>/dev/null | tail -1 | tr -d ' ')" \
    "$(du -sh target 2>/dev/null | cut -f1 || echo none)"
}

# Debian packages, installed only when missing.
apt_need() {
  local missing=()
  for p in "$@"; do dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p"); done
  [ ${#missing[@]} -eq 0 ] && return 0
  log "installing ${missing[*]}"
  local sudo=""
  [ "$(id -u)" -ne 0 ] && sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}"
}

if command -v apt-get >/dev/null 2>&1; then
  # A C++ compiler builds nv-flip, NVIDIA's ꟻLIP, which envmap's own is checked against
  # (crates/envmap-core/tests/flip.rs; envmap itself compiles no C or C++). Mesa gives Vulkan (lavapipe) and GL
  # (llvmpipe) without a GPU, so the GPU tests always have an adapter.
  # Xvfb runs the viewer's real window in the smoke test; winit loads the X11 and
  # xkbcommon libraries at run time.
  # Chromium runs the browser build's end-to-end test.
  apt_need pkg-config g++ mesa-vulkan-drivers libvulkan1 libegl1 libgl1-mesa-dri xvfb xauth \
    libx11-6 libx11-xcb1 libxcursor1 libxrandr2 libxi6 libxkbcommon0 libxkbcommon-x11-0 chromium
fi

# Mesa's Vulkan device-select layer probes Wayland and complains when this is unset.
if [ -z "${XDG_RUNTIME_DIR:-}" ]; then
  export XDG_RUNTIME_DIR="$(mktemp -d)"
fi

log "toolchain"
rustup component add rustfmt clippy >/dev/null 2>&1 || true
rustup target list --installed | grep -qx wasm32-unknown-unknown || rustup target add wasm32-unknown-unknown
cargo --version
# wasm-bindgen-cli must be the version of the wasm-bindgen crate in Cargo.lock. Installing
# it takes minutes, so only when the one on PATH differs.
wb_version=$(awk '/^name = "wasm-bindgen"$/ { getline; gsub(/[^0-9.]/, ""); print; exit }' Cargo.lock)
if [ "$(wasm-bindgen --version 2>/dev/null | awk '{print $2}')" != "$wb_version" ]; then
  log "installing wasm-bindgen-cli $wb_version"
  cargo install wasm-bindgen-cli --version "$wb_version" --locked || cargo install wasm-bindgen-cli --version "$wb_version"
fi
wasm-bindgen --version
log "node packages for the browser test"
(cd tests/web && npm ci --no-audit --no-fund)

log "cargo fmt --check"
cargo fmt --all --check
(cd fuzz && cargo fmt --check)

log "cargo clippy"
cargo clippy --workspace --all-targets --locked -- -D warnings
cargo clippy --target wasm32-unknown-unknown -p envmap-viewer --locked -- -D warnings
# The fuzz targets live outside the workspace (scripts/fuzz.sh runs them): keep them
# compiling and clean here; their findings are replayed by the core's tests.
cargo clippy --manifest-path fuzz/Cargo.toml --all-targets --locked -- -D warnings

log "cargo test"
# Tests that skip (no GPU adapter, no test data) list themselves here; see envmap-testkit.
skips=target/test-skips.txt
mkdir -p target && : > "$skips"
cargo test --workspace --locked
if [ -s "$skips" ]; then
  echo "skipped tests ($(wc -l < "$skips")):"
  cat "$skips"
else
  echo "no test skipped"
fi

log "viewer smoke test: a real window under Xvfb"
# Keep the smoke run's remembered settings away from the user's own.
# The binary `cargo test` built (a `cargo run` here would build wgpu and egui a second
# time: the tests' dev-dependencies turn on wgpu's counters, which changes their features).
XDG_DATA_HOME="$(mktemp -d)" timeout 300 xvfb-run -a -s "-screen 0 1280x800x24" \
  "${CARGO_TARGET_DIR:-target}/debug/envmap" --fresh --quit-after-frames 30
echo "viewer rendered 30 frames and exited cleanly"

log "browser build"
bash scripts/web-build.sh dist
gz=$(gzip -9 -c dist/envmap_viewer_bg.wasm | wc -c)
budget=$((4 * 1024 * 1024))
if [ "$gz" -ge "$budget" ]; then
  echo "the gzipped .wasm is $gz bytes, over the budget of $budget" >&2
  exit 1
fi
echo "size budget: $gz of $budget bytes gzipped"

log "browser end-to-end test: headless Chromium, WebGPU and WebGL2"
node tests/web/e2e.mjs dist

log "KTX2 files read by ktx-parse and three.js's KTX2Loader; the three.js convention against three.js"
node tests/web/threejs-ktx2.mjs "${CARGO_TARGET_DIR:-target}/debug/envmap"

log "all checks passed"
