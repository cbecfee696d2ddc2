#!/usr/bin/env bash
# Builds the libFuzzer harnesses with clang in their own build folder (build-fuzz/, address and
# undefined sanitizers, -DHASEL_FUZZ=ON) and runs each for a bounded time on its seed corpus
# (examples/ and tests/scenes/, models/, netlists/, plus the saved crashes in regress/).
# A crash, leak or sanitizer report fails the script and leaves the input in build-fuzz/crashes/:
# fix the code, then copy the input into tests/fuzz/regress/<harness>/ so that the replay ctest
# keeps it fixed.
# The pseudo-harness policy_vs_ngspice runs tests/circuit/policy_vs_ngspice.c on about 10
# generated netlists per second against the ngspice library under strace (seed: HASEL_FUZZ_SEED,
# default the date), instead of libFuzzer.
# Usage: tests/fuzz/run.sh [SECONDS_PER_HARNESS (default 30)] [HARNESS ...]
# Environment: HASEL_FUZZ_JOBS (parallel harnesses, default 1), CC (default clang).
set -euo pipefail
cd "$(dirname "$0")/../.."
seconds=${1:-30}
shift || true
harnesses=("$@")
[ "${#harnesses[@]}" -gt 0 ] || harnesses=(fuzz_scene fuzz_modelfile fuzz_netlist policy_vs_ngspice)
fuzzers=()
for h in "${harnesses[@]}"; do [ "$h" = policy_vs_ngspice ] || fuzzers+=("$h"); done
build=build-fuzz

CC=${CC:-clang} cmake -S . -B "$build" -DHASEL_FUZZ=ON -DCMAKE_BUILD_TYPE=Debug >/dev/null
targets=("${fuzzers[@]/%/_fuzz}")
[ "${#fuzzers[@]}" -eq "${#harnesses[@]}" ] || targets+=(policy_vs_ngspice)
cmake --build "$build" -j2 --target "${targets[@]}" >/dev/null

seeds() {
  case $1 in
    fuzz_scene) echo examples tests/scenes ;;
    fuzz_modelfile) echo models/materials models/designs models/muscles ;;
    fuzz_netlist) echo netlists ;;
  esac
}

mkdir -p "$build/crashes"
status=0
for h in "${fuzzers[@]}"; do
  corpus="$build/corpus/$h"
  mkdir -p "$corpus"
  dict=()
  [ -f "tests/fuzz/$h.dict" ] && dict=(-dict="tests/fuzz/$h.dict")
  # shellcheck disable=SC2046 # seeds is a list of folders
  if ASAN_OPTIONS=detect_leaks=1 LSAN_OPTIONS="suppressions=$PWD/tests/circuit/lsan.supp:print_suppressions=0" \
      "$build/tests/fuzz/${h}_fuzz" "${dict[@]}" -max_total_time="$seconds" -max_len=8192 -timeout=10 \
      -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$build/crashes/$h-" \
      "$corpus" "tests/fuzz/regress/$h" $(seeds "$h") >"$build/$h.log" 2>&1; then
    echo "fuzz: $h: $(grep -E '^stat::number_of_executed_units' "$build/$h.log" | awk '{print $2}') runs in ${seconds} s, no crash"
  else
    status=1
    echo "fuzz: $h FAILED (log $build/$h.log):"
    grep -E 'ERROR|SUMMARY|Test unit written' "$build/$h.log" | head -5
  fi
done
if [ "${#fuzzers[@]}" -ne "${#harnesses[@]}" ]; then
  seed=${HASEL_FUZZ_SEED:-$(date +%s)}
  if LSAN_OPTIONS="suppressions=$PWD/tests/circuit/lsan.supp:print_suppressions=0" \
      "$build/tests/policy_vs_ngspice" random $((seconds * 10)) "$seed" >"$build/policy_vs_ngspice.log" 2>&1; then
    echo "fuzz: policy_vs_ngspice: $(tail -1 "$build/policy_vs_ngspice.log") (seed $seed)"
  else
    status=1
    echo "fuzz: policy_vs_ngspice FAILED (seed $seed, log $build/policy_vs_ngspice.log):"
    grep -E -A3 '^FAIL' "$build/policy_vs_ngspice.log" | head -12
  fi
fi
exit $status
