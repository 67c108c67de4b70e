#!/usr/bin/env bash
# Long fuzzing runs of the libFuzzer targets (tests/fuzz/fuzz_<target>.cpp) in their own
# build tree (clang, -DTWINSPIN_FUZZ=ON), one target at a time.
#   tools/fuzz.sh [-r RUNS] [-m BYTES] [-s asan|ubsan] [-b DIR] [TARGET|all] [SECONDS]
#     TARGET    yaml_config, csv, state_file, command, gnss_fix, or all (default)
#     SECONDS   wall-clock limit per target, s (default 600)
#     -r RUNS   stop a target after RUNS executions instead (SECONDS still bounds it)
#     -m BYTES  the largest input the fuzzer makes (libFuzzer -max_len; default: libFuzzer's,
#               from the seeds). yaml-cpp reads ~3 MB/s and yaml_config reads each input
#               with four loaders: a 4 kB input costs ~5 ms even without sanitizers
#     -s asan   AddressSanitizer + UBSan (default; tree build-fuzz)
#     -s ubsan  UBSan only (tree build-fuzz-ubsan): several times faster on the YAML targets,
#               whose cost under ASan is yaml-cpp's allocations; crashes, aborts and UBSan
#               findings still stop the run, silent memory errors do not
#     -b DIR    the build tree (default: from -s)
# Each target starts from its seed corpus tests/fuzz/corpus/<target>/ and the inputs found
# by earlier runs (DIR/tests/fuzz/corpus/<target>/, where new ones go); a crash, a
# sanitizer finding, an uncaught exception, a timeout (10 s) or more than 2 GiB of memory
# stops it and leaves the input in DIR/tests/fuzz/<target>-crash-* (or -timeout-, -oom-).
# Prints the executions, the coverage and the corpus size of each target.
# Exit codes: 0 no finding, 1 a target found something (or the build failed), 2 bad arguments.
set -euo pipefail
cd "$(dirname "$0")/.."

usage() { sed -n '2,21p' "$0" | sed 's/^# \{0,1\}//'; }
runs="" build="" max_len="" kind=asan
while getopts "r:m:s:b:h" opt; do
  case "$opt" in
    r) runs=$OPTARG ;;
    m) max_len=$OPTARG ;;
    s) kind=$OPTARG ;;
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
if [ -n "$max_len" ] && ! [[ "$max_len" =~ ^[1-9][0-9]*$ ]]; then
  echo "fuzz.sh: -m BYTES must be a whole number >= 1, got '$max_len'" >&2
  exit 2
fi
case "$kind" in
  asan) sanitizers=address,undefined; build=${build:-build-fuzz} ;;
  ubsan) sanitizers=undefined; build=${build:-build-fuzz-ubsan} ;;
  *) echo "fuzz.sh: -s must be asan or ubsan, got '$kind'" >&2; exit 2 ;;
esac
command -v clang++ >/dev/null || { echo "fuzz.sh: clang++ is missing (tools/install-deps.sh)" >&2; exit 1; }

if [ ! -f "$build/CMakeCache.txt" ]; then
  cmake -S . -B "$build" -G Ninja -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O2 -gline-tables-only" \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -gline-tables-only" -DTWINSPIN_FUZZ=ON \
    -DTWINSPIN_BUILD_BENCH=OFF -DTWINSPIN_SANITIZE="$sanitizers" >/dev/null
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
  nice "$build/tests/fuzz/fuzz_$t" -max_total_time="$seconds" ${runs:+-runs=$runs} ${max_len:+-max_len=$max_len} -timeout=10 \
    -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$build/tests/fuzz/$t-" "$found" "tests/fuzz/corpus/$t" >"$log" 2>&1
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
