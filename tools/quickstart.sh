#!/usr/bin/env bash
# The README's two quick-start commands.
#   tools/quickstart.sh run    install what is missing, build, run the paper scenario on the
#                              simulator and print the accuracy table
#   tools/quickstart.sh test   install what is missing, build (warnings are errors), run ctest
set -euo pipefail
cd "$(dirname "$0")/.."

cmd=${1:-}
case "$cmd" in
  run|test) ;;
  *) echo "usage: $0 run|test" >&2; exit 2 ;;
esac

tools/install-deps.sh
jobs=$(nproc 2>/dev/null || echo 2)

if [ "$cmd" = test ]; then
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DTWINSPIN_WERROR=ON
  cmake --build build -j "$jobs"
  ctest --test-dir build --output-on-failure -j "$jobs"
else
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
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
