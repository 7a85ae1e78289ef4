#!/usr/bin/env bash
# The one test command: installs what the tests need, then runs every check.
# Used as-is by CI (.ci/run) and by developers: `bash scripts/test.sh`.
set -euo pipefail
cd "$(dirname "$0")/.."

log() { printf '\n==> %s\n' "$*"; }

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
  # pkg-config and a C++ compiler build nv-flip; Mesa gives Vulkan (lavapipe) and GL
  # (llvmpipe) without a GPU, so the GPU tests always have an adapter.
  # Xvfb runs the viewer's real window in the smoke test; winit loads the X11 and
  # xkbcommon libraries at run time.
  apt_need pkg-config g++ mesa-vulkan-drivers libvulkan1 libegl1 libgl1-mesa-dri xvfb xauth \
    libx11-6 libx11-xcb1 libxcursor1 libxrandr2 libxi6 libxkbcommon0 libxkbcommon-x11-0
fi

# Mesa's Vulkan device-select layer probes Wayland and complains when this is unset.
if [ -z "${XDG_RUNTIME_DIR:-}" ]; then
  export XDG_RUNTIME_DIR="$(mktemp -d)"
fi

log "toolchain"
rustup component add rustfmt clippy >/dev/null 2>&1 || true
cargo --version

log "cargo fmt --check"
cargo fmt --all --check

log "cargo clippy"
cargo clippy --workspace --all-targets --locked -- -D warnings

log "cargo test"
cargo test --workspace --locked

log "viewer smoke test: a real window under Xvfb"
# Keep the smoke run's remembered settings away from the user's own.
XDG_DATA_HOME="$(mktemp -d)" timeout 300 xvfb-run -a -s "-screen 0 1280x800x24" \
  cargo run --locked --quiet -- --fresh --quit-after-frames 30
echo "viewer rendered 30 frames and exited cleanly"

log "all checks passed"
