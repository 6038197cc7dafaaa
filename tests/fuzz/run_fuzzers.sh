#!/usr/bin/env bash
# Runs every libFuzzer target of a HYBRIDMAP_FUZZ build for a fixed time each (make fuzz).
#   tests/fuzz/run_fuzzers.sh BUILD_DIR SECONDS [NAME...]
# Seeds: tests/fuzz/corpus/<name>/ (read only); inputs libFuzzer finds go to
# BUILD_DIR/fuzz/corpus/<name>/, a crash, leak, timeout or out-of-memory input to
# BUILD_DIR/fuzz/artifacts/<name>/, the log to BUILD_DIR/fuzz/<name>.log. Prints one line per
# target (executions, rate, corpus size) and exits 1 when any target found something.
set -uo pipefail
build=$1
secs=$2
shift 2
src=$(cd "$(dirname "$0")" && pwd)
out=$build/fuzz
mkdir -p "$out"
names=("$@")
if [ ${#names[@]} -eq 0 ]; then
  for exe in "$build"/tests/fuzz/*_fuzz; do names+=("$(basename "$exe" _fuzz)"); done
fi
summary=$out/summary.txt
printf '%-14s %6s %12s %9s %7s  %s\n' target secs executions exec/s corpus result | tee "$summary"
failed=0
for name in "${names[@]}"; do
  exe=$build/tests/fuzz/${name}_fuzz
  seeds=$src/corpus/$name
  if [ ! -x "$exe" ] || [ ! -d "$seeds" ]; then
    echo "run_fuzzers: no executable $exe or no seed folder $seeds" >&2
    failed=1
    continue
  fi
  mkdir -p "$out/corpus/$name" "$out/artifacts/$name"
  log=$out/$name.log
  # One thread (ingest's OpenMP loops), 10 s per input is a hang, 2 GiB is a memory blow-up.
  # FUZZ_SEED (0: libFuzzer picks one) makes a run repeatable (tests/checks.mk).
  OMP_NUM_THREADS=1 "$exe" -seed="${FUZZ_SEED:-0}" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="$out/artifacts/$name/" \
    "$out/corpus/$name" "$seeds" >"$log" 2>&1
  status=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  corpus=$(find "$out/corpus/$name" "$seeds" -type f | wc -l)
  result=ok
  if [ $status -ne 0 ]; then
    result="FOUND (exit $status): $(grep -m1 -E 'ERROR|WARNING|SUMMARY|terminate|deadly' "$log" |
      cut -c1-120); input in $out/artifacts/$name/"
    failed=1
  fi
  printf '%-14s %6s %12s %9s %7s  %s\n' "$name" "$secs" "${execs:-?}" "${rate:-?}" "$corpus" \
    "$result" | tee -a "$summary"
done
exit $failed
