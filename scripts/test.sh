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
  apt_need pkg-config g++ mesa-vulkan-drivers libvulkan1 libegl1 libgl1-mesa-dri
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

log "all checks passed"
