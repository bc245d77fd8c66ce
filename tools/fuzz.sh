#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/, clang + ASan + UBSan, in build-fuzz/)
# and runs each for SECONDS (default 60), one after another. Prints the
# executions and crashes of each target; exits non-zero if any target found a
# crash, leak, timeout or out-of-memory input (kept in build-fuzz/artifacts/).
# Findings wholly inside Debian's libhdf5 (fuzz/classify_finding.sh says what
# that means) are listed and kept but do not fail the run.
# Usage: tools/fuzz.sh [SECONDS]
set -euo pipefail
cd "$(dirname "$0")/.."
SECS="${1:-60}"
case "$SECS" in '' | *[!0-9]*) echo "fuzz: SECONDS must be a whole number, got '$SECS'" >&2; exit 2 ;; esac

bash tools/setup.sh clang libclang-rt-14-dev

BUILD=build-fuzz
TARGETS=(fuzz_run_config fuzz_prepare_config fuzz_sample_reader fuzz_checkpoint_reader)
log="$BUILD.log"
CC=clang CXX=clang++ cmake -S . -B "$BUILD" -DQUICKSAND_FUZZ=ON -DQUICKSAND_BUILD_TESTS=OFF \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo > "$log" 2>&1 || { cat "$log"; exit 1; }
cmake --build "$BUILD" -j"$(nproc)" --target "${TARGETS[@]}" >> "$log" 2>&1 || { tail -50 "$log"; exit 1; }
rm -f "$log"

# UBSan reports abort (-fno-sanitize-recover) with a stack; leaks are checked.
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export ASAN_OPTIONS="detect_leaks=1"
failed=0
printf '%-22s %12s %8s %s\n' target executions crashes artifacts
for t in "${TARGETS[@]}"; do
  kind="${t#fuzz_}"
  [ "$t" = fuzz_sample_reader ] && kind=sample
  [ "$t" = fuzz_checkpoint_reader ] && kind=checkpoint
  # Seeds and past findings (fuzz/regressions: each must now fail cleanly).
  seeds=(fuzz/corpus/$kind)
  [ -n "$(ls -A fuzz/regressions/$kind 2>/dev/null)" ] && seeds+=(fuzz/regressions/$kind)
  work="$BUILD/corpus/$t"           # grows; the seeds in fuzz/corpus stay as they are
  art="$BUILD/artifacts/$t"
  mkdir -p "$work" "$art"
  dict=()
  case "$t" in fuzz_run_config | fuzz_prepare_config) dict=(-dict=fuzz/json.dict) ;; esac
  # Runs until SECS are used up. A finding wholly inside libhdf5 (see
  # fuzz/classify_finding.sh) is kept under $art/libhdf5 and fuzzing goes on;
  # any other finding ends the target and fails the run.
  execs=0 crashes=0 third_party=0 third_party_logs=()
  deadline=$(( $(date +%s) + SECS ))
  while :; do
    left=$(( deadline - $(date +%s) ))
    [ "$left" -gt 0 ] || break
    out="$BUILD/$t.log"
    rc=0
    touch "$out.start"
    "$BUILD/bin/$t" -max_total_time="$left" -timeout=20 -rss_limit_mb=2560 -print_final_stats=1 \
      -artifact_prefix="$art/" "${dict[@]}" "$work" "${seeds[@]}" > "$out" 2>&1 || rc=$?
    n=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$out" | grep -o '[0-9]*$' | tail -1 || true)
    [ -n "$n" ] || n=$(grep -oE '^#[0-9]+' "$out" | tail -1 | tr -d '#' || true)
    execs=$(( execs + ${n:-0} ))
    found=$(find "$art" -maxdepth 1 -type f \( -name 'crash-*' -o -name 'leak-*' -o -name 'timeout-*' \
      -o -name 'oom-*' -o -name 'slow-unit-*' \) -newer "$out.start" 2>/dev/null || true)
    rm -f "$out.start"
    [ "$rc" -eq 0 ] && break
    if [ -n "$found" ] && [ "$(bash fuzz/classify_finding.sh "$out")" = libhdf5 ]; then
      mkdir -p "$art/libhdf5"
      mv $found "$art/libhdf5/"
      cp "$out" "$art/libhdf5/$(basename $found).log"
      third_party_logs+=("$art/libhdf5/$(basename $found).log")
      third_party=$(( third_party + 1 ))
      continue
    fi
    crashes=$(printf '%s' "$found" | grep -c . || true)
    [ "$crashes" -gt 0 ] || crashes=1   # failed without an artifact: still a failure
    break
  done
  note=""
  [ "$crashes" -gt 0 ] && note="$art (log: $out)"
  [ "$third_party" -gt 0 ] && note="$note inside libhdf5: $third_party (kept in $art/libhdf5)"
  printf '%-22s %12s %8s %s\n' "$t" "$execs" "$crashes" "$note"
  if [ "$crashes" -gt 0 ]; then
    failed=1
    # The whole report (stacks included): CI keeps only what is printed.
    awk '/ERROR: |runtime error|^fuzz: /{p=1} p' "$out" | grep -v '^MS: \|^artifact_prefix\|^Base64' \
      | head -60 | sed 's/^/    /'
  fi
  for l in "${third_party_logs[@]}"; do   # this run's findings only, not older ones kept there
    grep -m1 -E 'ERROR: ' "$l" | sed 's/^/    libhdf5: /'
  done
done
if [ "$failed" -ne 0 ]; then
  echo "fuzz: FAILED (reproduce: $BUILD/bin/TARGET ARTIFACT)"
  exit 1
fi
echo "fuzz: no crashes"
