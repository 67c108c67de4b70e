#!/usr/bin/env bash
# Long fuzzing runs of the libFuzzer targets (tests/fuzz/fuzz_<target>.cpp) in their own
# build tree (clang, AddressSanitizer + UBSan, -DTWINSPIN_FUZZ=ON), one target at a time.
#   tools/fuzz.sh [-r RUNS] [-b DIR] [TARGET|all] [SECONDS]
#     TARGET    yaml_config, csv, state_file, command, gnss_fix, or all (default)
#     SECONDS   wall-clock limit per target, s (default 600)
#     -r RUNS   stop a target after RUNS executions instead (SECONDS still bounds it)
#     -b DIR    the build tree (default build-fuzz)
# Each target starts from its seed corpus tests/fuzz/corpus/<target>/ and the inputs found
# by earlier runs (DIR/tests/fuzz/corpus/<target>/, where new ones go); a crash, a
# sanitizer finding, an uncaught exception, a timeout (10 s) or more than 2 GiB of memory
# stops it and leaves the input in DIR/tests/fuzz/<target>-crash-* (or -timeout-, -oom-).
# Prints the executions, the coverage and the corpus size of each target.
# Exit codes: 0 no finding, 1 a target found something (or the build failed), 2 bad arguments.
set -euo pipefail
cd "$(dirname "$0")/.."

usage() { sed -n '2,14p' "$0" | sed 's/^# \{0,1\}//'; }
runs="" build=build-fuzz
while getopts "r:b:h" opt; do
  case "$opt" in
    r) runs=$OPTARG ;;
    b) build=$OPTARG ;;
    h) usage; exit 0 ;;
    *) usage >&2; exit 2 ;;
  esac
done
shift $((OPTIND - 1))
target=${1:-all}
seconds=${2:-600}
all_targets=$(ls tests/fuzz/fuzz_*.cpp | sed 's|.*/fuzz_||; s|\.cpp$||')
if [ "$target" = all ]; then
  targets=$all_targets
elif echo "$all_targets" | grep -qx "$target"; then
  targets=$target
else
  echo "fuzz.sh: unknown target '$target' (known: all $(echo $all_targets))" >&2
  exit 2
fi
if ! [[ "$seconds" =~ ^[0-9]+$ ]] || [ "$seconds" -lt 1 ]; then
  echo "fuzz.sh: SECONDS must be a whole number >= 1, got '$seconds'" >&2
  exit 2
fi
if [ -n "$runs" ] && ! [[ "$runs" =~ ^[0-9]+$ ]]; then
  echo "fuzz.sh: RUNS must be a whole number, got '$runs'" >&2
  exit 2
fi
command -v clang++ >/dev/null || { echo "fuzz.sh: clang++ is missing (tools/install-deps.sh)" >&2; exit 1; }

san="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer"
if [ ! -f "$build/CMakeCache.txt" ]; then
  CC=clang CXX=clang++ cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DTWINSPIN_FUZZ=ON \
    -DTWINSPIN_BUILD_BENCH=OFF -DCMAKE_C_FLAGS="$san" -DCMAKE_CXX_FLAGS="$san" \
    -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" >/dev/null
fi
# shellcheck disable=SC2046
cmake --build "$build" -j "$(nproc 2>/dev/null || echo 2)" --target $(for t in $targets; do echo "fuzz_$t"; done)

status=0
printf '%-12s %12s %10s %8s %8s %s\n' target executions exec/s cov corpus result
for t in $targets; do
  found="$build/tests/fuzz/corpus/$t"
  mkdir -p "$found"
  log="$build/tests/fuzz/$t.log"
  set +e
  nice "$build/tests/fuzz/fuzz_$t" -max_total_time="$seconds" ${runs:+-runs=$runs} -timeout=10 -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="$build/tests/fuzz/$t-" "$found" "tests/fuzz/corpus/$t" >"$log" 2>&1
  rc=$?
  set -e
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | sed 's/cov: //')
  corpus=$(find "$found" -type f | wc -l)
  result=ok
  if [ "$rc" -ne 0 ]; then
    result="FINDING (exit $rc, log $log)"
    status=1
  fi
  printf '%-12s %12s %10s %8s %8s %s\n' "$t" "${execs:-?}" "${rate:-?}" "${cov:-?}" "$corpus" "$result"
done
exit $status
