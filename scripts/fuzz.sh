#!/usr/bin/env bash
# Coverage-guided fuzzing of every loader, on the stable toolchain (libFuzzer through
# cargo-fuzz with --sanitizer none: there is no nightly here).
#
#   scripts/fuzz.sh [SECONDS] [TARGET...]     each target for SECONDS (default 60)
#   FUZZ_JOBS=2 scripts/fuzz.sh 1800          two targets at a time
#
# Targets: env_image (one image: PNG, JPEG, HDR, EXR, KTX2; crosses, strips, panoramas),
# env_faces (six faces), gltf_json (.gltf with embedded data), glb (.glb). Seeds come
# from the test data (ENVMAP_TEST_DATA, else tests/data) and tiny generated layouts;
# the corpus grows in target/fuzz-corpus/TARGET between runs. A crash, a hang (over
# 10 s) or a process over 1 GiB resident (the targets load under a 64 MiB budget) is
# saved in fuzz/artifacts/TARGET/: minimise it (cargo fuzz tmin), check it in under
# tests/data/fuzz-regressions/ and add a test. Each target's last line of statistics
# (executions, coverage) goes to target/fuzz-report.txt.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(env_image env_faces gltf_json glb ktx2 scene_file)
jobs="${FUZZ_JOBS:-1}"
data="${ENVMAP_TEST_DATA:-tests/data}"

command -v cargo-fuzz >/dev/null || cargo install cargo-fuzz || cargo install cargo-fuzz --locked
corpus=target/fuzz-corpus
mkdir -p "$corpus" target/fuzz-logs
(cd fuzz && cargo run --quiet --release --bin seeds -- "../$data" "../$corpus" ../assets)
for t in "${targets[@]}"; do
  (cd fuzz && cargo fuzz build --sanitizer none -O "$t")
done

run() {
  local t="$1"
  mkdir -p "fuzz/artifacts/$t" "$corpus/$t"
  # libFuzzer exits non-zero when it finds something; the report says what.
  (cd fuzz && cargo fuzz run --sanitizer none -O "$t" "../$corpus/$t" -- \
      -max_total_time="$seconds" -timeout=10 -rss_limit_mb=1024 -max_len=1048576 \
      -print_final_stats=1 -artifact_prefix="artifacts/$t/") >"target/fuzz-logs/$t.log" 2>&1 || true
}

running=0
for t in "${targets[@]}"; do
  run "$t" &
  running=$((running + 1))
  if [ "$running" -ge "$jobs" ]; then wait -n; running=$((running - 1)); fi
done
wait

: >target/fuzz-report.txt
status=0
for t in "${targets[@]}"; do
  log="target/fuzz-logs/$t.log"
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  last=$(grep -E '^#[0-9]+' "$log" | tail -1 || true)
  found=$(find "fuzz/artifacts/$t" -type f | wc -l)
  echo "$t: ${seconds}s, $execs executions, last: $last, findings: $found" | tee -a target/fuzz-report.txt
  [ "$found" -eq 0 ] || status=1
done
exit "$status"
