#!/usr/bin/env bash
# Serve the browser build (scripts/web-build.sh) on http://127.0.0.1:${PORT:-8080}/ for a
# local look. Localhost counts as a secure context, which WebGPU requires.
set -euo pipefail
cd "$(dirname "$0")/.."
dir="${1:-dist}"
[ -f "$dir/index.html" ] || { echo "no $dir/index.html: run scripts/web-build.sh first" >&2; exit 1; }
echo "envmap at http://127.0.0.1:${PORT:-8080}/ (add ?backend=webgl2 to force WebGL2)"
exec python3 -m http.server "${PORT:-8080}" --bind 127.0.0.1 --directory "$dir"
