#!/usr/bin/env bash
# Lint: clang-format (check only, never rewrites) and clang-tidy with the repository's
# .clang-format and .clang-tidy. Not part of the test command.
#
#   tools/lint.sh [--no-format] [--no-tidy] [-j N] [PATH...]
#
# PATH...: files or directories to check (default: daemon idl sensors fusion motor tools
# tests bench, those that exist). clang-format checks *.h and *.cpp; clang-tidy runs on
# the *.cpp files and reports on the project's headers they include (HeaderFilterRegex).
#
# The compilation database comes from a separate build tree, build-lint/ (configured,
# not built). clang-tidy is run per file, in parallel: Debian's run-clang-tidy-14 neither
# takes --warnings-as-errors nor fails on findings.
#
# Environment: CLANG_FORMAT, CLANG_TIDY (default clang-format / clang-tidy, else the -14
# names), LINT_BUILD_DIR (default build-lint).
#
# Exit status: 0 clean, 1 findings, 2 setup error (tool missing, cmake failed).
set -euo pipefail
cd "$(dirname "$0")/.."

run_format=1
run_tidy=1
jobs=$(nproc 2>/dev/null || echo 2)
paths=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --no-format) run_format=0 ;;
    --no-tidy) run_tidy=0 ;;
    -j) jobs="$2"; shift ;;
    -j*) jobs="${1#-j}" ;;
    -h|--help) sed -n '2,18p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "lint.sh: unknown option $1" >&2; exit 2 ;;
    *) paths+=("$1") ;;
  esac
  shift
done

find_tool() {  # find_tool VAR name: the first of $VAR, name, name-14 on PATH
  local override="${!1:-}" name="$2"
  for t in ${override:+"$override"} "$name" "$name-14"; do
    if command -v "$t" >/dev/null 2>&1; then command -v "$t"; return 0; fi
  done
  echo "lint.sh: $name not found (install clang-format / clang-tidy, or set $1)" >&2
  return 2
}

if [[ ${#paths[@]} -eq 0 ]]; then
  for d in daemon idl sensors fusion motor tools tests bench; do
    [[ -d "$d" ]] && paths+=("$d")
  done
fi
mapfile -t sources < <(find "${paths[@]}" -type f \( -name '*.h' -o -name '*.cpp' \) | sort)
mapfile -t units < <(printf '%s\n' "${sources[@]}" | grep '\.cpp$' || true)

status=0

# ---- clang-format ------------------------------------------------------------------------
if [[ $run_format -eq 1 ]]; then
  clang_format=$(find_tool CLANG_FORMAT clang-format) || exit 2
  echo "== clang-format ($("$clang_format" --version | sed 's/.*version //')): ${#sources[@]} files"
  unformatted=0
  for f in "${sources[@]}"; do
    if ! "$clang_format" --dry-run --Werror "$f" 2>/dev/null; then
      n=$(diff <(cat "$f") <("$clang_format" "$f") | grep -c '^<' || true)
      echo "  $f: $n lines would change"
      unformatted=$((unformatted + 1))
    fi
  done
  if [[ $unformatted -gt 0 ]]; then
    echo "clang-format: $unformatted files not formatted (see: $clang_format FILE | diff FILE -)"
    status=1
  else
    echo "clang-format: clean"
  fi
fi

# ---- clang-tidy --------------------------------------------------------------------------
if [[ $run_tidy -eq 1 && ${#units[@]} -gt 0 ]]; then
  clang_tidy=$(find_tool CLANG_TIDY clang-tidy) || exit 2
  build="${LINT_BUILD_DIR:-build-lint}"
  echo "== cmake: compilation database in $build/"
  mkdir -p "$build"
  if ! cmake -S . -B "$build" -DCMAKE_EXPORT_COMPILE_COMMANDS=ON \
      -DTWINSPIN_BUILD_TESTS=ON -DTWINSPIN_BUILD_BENCH=ON >"$build/lint-cmake.log" 2>&1; then
    cat "$build/lint-cmake.log" >&2
    echo "lint.sh: cmake configure failed" >&2
    exit 2
  fi

  logs="$build/lint-logs"
  rm -rf "$logs"
  mkdir -p "$logs"
  echo "== clang-tidy ($("$clang_tidy" --version | sed -n 's/.*version //p' | head -1)): ${#units[@]} files, $jobs jobs"
  export clang_tidy build logs
  # One log per translation unit (no interleaving); a file's .rc holds clang-tidy's status.
  printf '%s\n' "${units[@]}" | xargs -P "$jobs" -I{} bash -c '
    f="$1"; log="$logs/${f//\//__}"
    "$clang_tidy" --quiet -p "$build" "$f" >"$log.log" 2>&1; echo $? >"$log.rc"
    grep -qE ": (warning|error): " "$log.log" && echo "  $f: findings" || true
  ' _ {}

  # Headers are seen by several translation units: report each diagnostic once.
  diagnostics=$(cat "$logs"/*.log | grep -E '^[^ ].*:[0-9]+:[0-9]+: (warning|error): ' |
    sed "s|^$PWD/||" | sort -u || true)
  failed=$(grep -lv '^0$' "$logs"/*.rc || true)
  if [[ -n "$diagnostics" ]]; then
    echo
    echo "$diagnostics"
    echo
    echo "clang-tidy: $(echo "$diagnostics" | wc -l) findings by check:"
    echo "$diagnostics" | grep -oE '\[[^]]+\]$' | sort | uniq -c | sort -rn
    echo "(full output with source context: $logs/)"
    status=1
  elif [[ -n "$failed" ]]; then
    echo "clang-tidy failed without diagnostics on:" $failed
    status=1
  else
    echo "clang-tidy: clean"
  fi
fi

exit $status
