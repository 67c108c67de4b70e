#!/usr/bin/env bash
# The README's quick-start commands.
#   tools/quickstart.sh run    install what is missing, build, start RouDi and twinspind on the
#                              simulator (real time) and show `twinspinctl monitor` (Ctrl-C ends
#                              everything cleanly)
#   tools/quickstart.sh demo   install what is missing, build, run the paper scenario offline
#                              (simulate -> replay -> evaluate) and print the accuracy table
#   tools/quickstart.sh test   install what is missing, build (warnings are errors), run ctest
# run and test make config/dds-certs/ (DDS Security on the command domain) when it is missing.
set -euo pipefail
cd "$(dirname "$0")/.."

cmd=${1:-}
case "$cmd" in
  run|demo|test) ;;
  *) echo "usage: $0 run|demo|test" >&2; exit 2 ;;
esac

tools/install-deps.sh
jobs=$(nproc 2>/dev/null || echo 2)
# Ninja (tools/install-deps.sh installs it) schedules the ~300 targets better than make; a
# build/ made earlier keeps the generator it was made with (cmake refuses to switch).
generator=(-G Ninja)
[ -f build/CMakeCache.txt ] && generator=()
# The command domain's DDS Security files (config/sim.yaml: dds.security.dir: dds-certs).
if [ "$cmd" != demo ] && [ ! -e config/dds-certs/ca.pem ]; then
  echo "== making the DDS Security certificates (tools/make-dds-certs.sh config/dds-certs)"
  tools/make-dds-certs.sh config/dds-certs
fi

if [ "$cmd" = test ]; then
  cmake -S . -B build "${generator[@]}" -DCMAKE_BUILD_TYPE=Release -DTWINSPIN_WERROR=ON
  cmake --build build -j "$jobs"
  ctest --test-dir build --output-on-failure -j "$jobs"
elif [ "$cmd" = run ]; then
  cmake -S . -B build "${generator[@]}" -DCMAKE_BUILD_TYPE=Release
  cmake --build build -j "$jobs" --target twinspind twinspinctl
  logs=$(mktemp -d)
  roudi_pid="" daemon_pid=""
  cleanup() {
    # The daemon first (it closes DDS cleanly), then RouDi (which SIGTERMs its clients).
    [ -n "$daemon_pid" ] && kill -TERM "$daemon_pid" 2>/dev/null && wait "$daemon_pid" || true
    [ -n "$roudi_pid" ] && kill -TERM "$roudi_pid" 2>/dev/null && wait "$roudi_pid" || true
    echo "== logs in $logs"
  }
  trap cleanup EXIT
  # setsid: Ctrl-C reaches the monitor only; cleanup() stops the others in order.
  # A live RouDi is bound to /tmp/roudi (a stale socket file is not listed by ss).
  if ss -x -a 2>/dev/null | grep -q ' /tmp/roudi '; then
    echo "== RouDi is already running: using it"
  else
    echo "== starting RouDi (iox-roudi -c config/roudi.toml)"
    setsid iox-roudi -c config/roudi.toml >"$logs/roudi.log" 2>&1 &
    roudi_pid=$!
    sleep 1
  fi
  echo "== starting twinspind on the simulator (config/sim.yaml); log: $logs/twinspind.log"
  setsid build/daemon/twinspind --config config/sim.yaml >"$logs/twinspind.log" 2>&1 &
  daemon_pid=$!
  sleep 1
  echo "== twinspinctl monitor (Ctrl-C ends; in another terminal: build/tools/twinspinctl mode alignment --heading-deg 0)"
  build/tools/twinspinctl monitor || true
else
  cmake -S . -B build "${generator[@]}" -DCMAKE_BUILD_TYPE=Release
  cmake --build build -j "$jobs" --target twinspin-sim twinspin-replay twinspin-eval
  out=$(mktemp -d)
  trap 'rm -rf "$out"' EXIT
  echo "== simulating the paper scenario (MODEL.md §10, 3600 s at 100 Hz)"
  build/tools/twinspin-sim --scenario paper --duration 3600 --rate 100 --seed 1 -o "$out/paper"
  echo "== replaying it through the filter and the attitude"
  build/tools/twinspin-replay "$out/paper.samples.csv" -o "$out/paper.estimates.csv" --decimate 10
  echo "== errors against the simulator's truth (t >= 100 s)"
  build/tools/twinspin-eval "$out/paper.estimates.csv" "$out/paper.truth.csv" --truth-yaml "$out/paper.truth.yaml" --from 100
fi
