#!/usr/bin/env bash
# The suite under the sanitizers, each in a build tree of its own (clang; tools/install-deps.sh).
#   tools/sanitize.sh asan   AddressSanitizer + LeakSanitizer + UndefinedBehaviorSanitizer,
#                            build-asan/, the whole suite and the libFuzzer targets over
#                            their seed corpora (Fuzz.*)
#   tools/sanitize.sh tsan   ThreadSanitizer, build-tsan/, the tests that run threads (the
#                            queue, the daemon's threads and processes, the drivers' threads)
#                            and the programs they start
# Extra arguments go to the cmake configure step (e.g. -DTWINSPIN_FUZZ=OFF).
# Every process reports into $tree/sanitizer-logs/ (the tests start twinspind, twinspinctl and
# the tools as children, whose stderr the tests read): any report there fails the run, even
# when the test that started the process did not look at its exit code. Exit 0 clean, 1 a test
# failed or a sanitizer reported, 2 bad arguments.
set -euo pipefail
cd "$(dirname "$0")/.."

kind=${1:-}
# The filter and simulator math (fusion/, sensors/sim/) leave out UBSan's per-access checks:
# with them the estimator tests ran 9x slower than without UBSan, without them 4.8x (one
# grid-bank test, clang -O2); AddressSanitizer still checks those accesses.
math_exclude=alignment,null,pointer-overflow,vptr
case "$kind" in
  asan) sanitize=address,undefined; extra=(-DTWINSPIN_FUZZ=ON -DTWINSPIN_SANITIZE_MATH_EXCLUDE=$math_exclude) ;;
  tsan) sanitize=thread; extra=() ;;
  *) echo "usage: $0 asan|tsan [cmake -D options]" >&2; exit 2 ;;
esac
shift
tree=build-$kind
jobs=$(nproc 2>/dev/null || echo 2)
supp=$PWD/tools/sanitizers
logs=$PWD/$tree/sanitizer-logs

# The threaded tests: the queue, the worker pool (and a grid bank stepped through it), the
# step generators' threads, the daemon as a process on the bus (its sensor, fusion, motor and
# state-writer threads driving the simulated drivers, Cyclone's threads, the CLI). Their
# targets build twinspind and twinspinctl, which they start. Not test_daemon_core: the
# fusion thread's core without threads (no thread is ever started in it, checked with
# strace -f), where TSan has nothing to check; it took 190 s of this stage's 314 s of CPU.
# It runs in the Release and the ASan stages.
tsan_tests=(test_spsc_queue test_worker_pool test_wakeup test_step_faults test_daemon_bus test_daemon_bus_notify
            test_daemon_bus_state test_daemon_bus_transport)
tsan_regex='^(SpscQueue|WorkerPool|GridBankThreads|Wakeup|StepTiming|StepGenerator|DaemonBus|DaemonNotify|DaemonState|LearnedState|Transport)\.'

# -O2 with line tables; asserts stay on. At -O1 Eigen's small functions are not inlined and
# the estimator tests ran ~100x slower than in Release (30-160 s each), more than the CI
# budget affords.
cmake -S . -B "$tree" -G Ninja -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O2 -gline-tables-only" \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -gline-tables-only" -DTWINSPIN_WERROR=ON \
  -DTWINSPIN_BUILD_BENCH=OFF -DTWINSPIN_SANITIZE="$sanitize" "${extra[@]}" "$@"

start=$SECONDS
if [ "$kind" = asan ]; then
  cmake --build "$tree" -j "$jobs"
else
  cmake --build "$tree" -j "$jobs" --target "${tsan_tests[@]}"
fi

echo "== $kind: built in $((SECONDS - start)) s"
start=$SECONDS
rm -rf "$logs"
mkdir -p "$logs"
# exitcode 86: distinct from the tools' own codes (1 failed, 2 bad input) that tests expect.
common="exitcode=86:halt_on_error=1:log_path=$logs/report"
# No detect_stack_use_after_return: its fake stacks slowed twinspind so much that it missed
# the daemon tests' deadlines on a busy 2-core machine.
export ASAN_OPTIONS="$common:detect_leaks=1:strict_string_checks=1"
export LSAN_OPTIONS="suppressions=$supp/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="$common:print_stacktrace=1:suppressions=$supp/ubsan.supp"
export TSAN_OPTIONS="$common:second_deadlock_stack=1:suppressions=$supp/tsan.supp"

ctest_args=(--test-dir "$tree" --output-on-failure --timeout 600)
[ "$kind" = tsan ] && ctest_args+=(-R "$tsan_regex")
# Runs that repeat the code paths of shorter tests which do run here, over more data or more
# seeds, at 5-11x their Release time: they run in the Release stage only.
#   * the Monte Carlo consistency runs (NEES/NIS over many seeds; 122 s and 62 s of the ASan
#     stage's CPU);
#   * the long simulated runs: four GNSS-aided accuracy runs (GnssAidedEstimator; its
#     accuracy gate test, the aided rows and the daemon's GNSS-aided tests stay), the tilt over a long moving run, the
#     realistic rig's 20 min, the bank's theta on and between grid points (20 min of a bank of
#     5 and 6; 97 s of the ASan stage for the two on the grid);
#   * the gap runs' second and third seeds (the first seed of each kind stays).
asan_release_only='[.]MonteCarlo|^GnssAidedEstimator[.](HeadingConverges|OutliersAre|OutageFalls|AttitudeErrorIs)'
asan_release_only+='|^GravityUpdate[.]TiltStaysBoundedInALongMovingRun$'
asan_release_only+='|^FilterRigErrors[.]RealisticRig|^GridBank[.]ThetaBetween|^StillAndMoving/ThetaOnTheGrid[.]|^Seeds/[A-Za-z]+WithGaps[.].*/[4578]$'
exclude=()
[ "$kind" = asan ] && exclude=(-E "$asan_release_only")
# TSan maps its shadow at fixed addresses; with the kernel's high mmap entropy
# (vm.mmap_rnd_bits > 28) a randomised layout collides with it. Without randomisation the
# layout is the one TSan expects; children inherit the personality.
no_aslr=()
if [ "$kind" = tsan ] && [ "$(cat /proc/sys/vm/mmap_rnd_bits 2>/dev/null || echo 0)" -gt 28 ]; then
  no_aslr=(setarch "$(uname -m)" -R)
fi
# iceoryx allows one RouDi per machine: the tests labelled roudi run one at a time under the
# machine-wide lock that every test run takes for them, the others in parallel.
lock=${TWINSPIN_ROUDI_LOCK:-/tmp/twinspin-roudi.lock}

# One ctest run under that lock: ctest's RESOURCE_LOCK keeps the roudi tests one at a time
# while the others fill the remaining cores (two runs, the roudi tests after the rest, left
# one core idle for ~4 min of the ASan stage).
status=0
flock "$lock" "${no_aslr[@]}" ctest "${ctest_args[@]}" -j "$jobs" "${exclude[@]}" || status=1
echo "== $kind: suite ran in $((SECONDS - start)) s"
if compgen -G "$logs/report*" >/dev/null; then
  echo "== sanitizer reports ($kind):" >&2
  for f in "$logs"/report*; do
    echo "--- $f" >&2
    cat "$f" >&2
  done
  status=1
fi
exit $status
