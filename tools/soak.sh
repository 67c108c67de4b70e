#!/usr/bin/env bash
# tools/soak.sh: twinspind on the virtual clock for HOURS simulated hours, with commands,
# GNSS outages and IMU dropouts thrown in, then killed with SIGKILL at random points.
#
#   1. Soak: one run of HOURS simulated hours (sim.time_scale 0, as fast as the CPU
#      allows). IMU dropouts (10-40 s, every ~30 min of sample time) and GNSS outages
#      (2-10 min, every ~2 h) are in the sim config; twinspinctl sends a random command
#      (mode alignment / autonomous / gnss-aided, calibrate encoders, calibrate cancel)
#      every 1-3 s. RSS, open fds and threads are read from /proc/PID every 0.5 s.
#      After the warm-up (the first fifth of the samples) and up to the shutdown (the last
#      2 s, when the threads end) they must stay flat:
#        threads: the warm-up count, or 1 above it: Cyclone's security plugins start one
#                 thread at the first secured client's handshake and keep it (a thread per
#                 command would show as more over the run's commands);
#        fds:     at most 2 above it (the state file's .tmp while a save is under way);
#        RSS:     at most 8 MiB above it. A leak of one 16-byte allocation per sample
#                 would be 5.5 MiB per simulated hour at 100 Hz; a leak per command or
#                 per GNSS fix shows the same way over the run.
#      Every command must be answered (twinspinctl exit 0 done or 1 refused, not 2: no reply).
#   2. Kill: KILLS times, start the daemon, SIGKILL it during its start (one in four) or
#      0-3 s (wall) past "ready".
#      Every start after the first must log "prior loaded" (never "ignored": corrupt,
#      unusable), and the state file's saved_unix_s never goes back: the file is always
#      the last complete save.
# Without RouDi (UDP; shared memory off), on domain ids of its own.
set -euo pipefail

usage() {
  cat <<EOF
usage: tools/soak.sh [options] HOURS
  HOURS          simulated hours of the soak run (e.g. 24; 0.5 for a short check)
  --kills N      SIGKILL/restart cycles after the soak (default 50)
  --daemon PATH  twinspind (default build/daemon/twinspind)
  --ctl PATH     twinspinctl (default build/tools/twinspinctl)
  --seed N       random seed for dropouts, outages, commands and kill points (default 1)
  --keep DIR     work in DIR and keep it (default: a temp dir, removed on success)
  --no-rss-check RSS is sampled and printed but not judged: for a daemon built with
                 AddressSanitizer, whose quarantine holds freed memory (up to 256 MiB)
                 so that RSS grows until it is full; LeakSanitizer's check at the
                 daemon's exit finds the leaks there instead
  --lock FILE    hold flock(1) on FILE for the run (the machine-wide daemon-test lock),
                 unless a parent process holds it already (flock FILE ctest ...)
Prints the resource samples' summary and one line per kill. Exit 0 all checks passed,
1 a check failed (the reason is printed), 2 bad arguments.
EOF
}

root=$(cd "$(dirname "$0")/.." && pwd)
daemon=$root/build/daemon/twinspind
ctl=$root/build/tools/twinspinctl
kills=50
seed=1
keep=""
lock=""
hours=""
rss_check=1
while [[ $# -gt 0 ]]; do
  case $1 in
    --kills) kills=${2:?}; shift 2 ;;
    --daemon) daemon=${2:?}; shift 2 ;;
    --ctl) ctl=${2:?}; shift 2 ;;
    --seed) seed=${2:?}; shift 2 ;;
    --keep) keep=${2:?}; shift 2 ;;
    --lock) lock=${2:?}; shift 2 ;;
    --no-rss-check) rss_check=0; shift ;;
    -h|--help) usage; exit 0 ;;
    -*) echo "soak: unknown option $1" >&2; usage >&2; exit 2 ;;
    *) [[ -z $hours ]] || { echo "soak: one HOURS only" >&2; exit 2; }; hours=$1; shift ;;
  esac
done
[[ -n $hours ]] || { usage >&2; exit 2; }
[[ $hours =~ ^[0-9]+([.][0-9]+)?$ ]] || { echo "soak: HOURS must be a positive number, got '$hours'" >&2; exit 2; }
[[ $kills =~ ^[0-9]+$ ]] || { echo "soak: --kills must be a count, got '$kills'" >&2; exit 2; }
for exe in "$daemon" "$ctl"; do
  [[ -x $exe ]] || { echo "soak: $exe not found or not executable (build twinspind and twinspinctl)" >&2; exit 2; }
done
RANDOM=$seed

# True when an ancestor keeps $lock open (flock(1) holds its fd while its command runs).
lock_held_above() {
  local p=$PPID fd
  while ((p > 1)); do
    for fd in /proc/"$p"/fd/*; do
      [[ $(readlink "$fd" 2>/dev/null) == "$lock" ]] && return 0
    done
    p=$(awk '/^PPid:/ { print $2 }' "/proc/$p/status" 2>/dev/null) || return 1
    [[ -n $p ]] || return 1
  done
  return 1
}
if [[ -n $lock ]]; then
  lock=$(realpath -m "$lock")
  if ! lock_held_above; then
    exec 9>>"$lock"
    flock 9
  fi
fi

if [[ -n $keep ]]; then
  work=$keep
  mkdir -p "$work"
else
  work=$(mktemp -d /tmp/twinspin-soak.XXXXXX)
fi
pid=""
cleanup() {
  if [[ -n $pid ]] && kill -0 "$pid" 2>/dev/null; then kill -KILL "$pid" 2>/dev/null || true; fi
}
trap cleanup EXIT
fail() {
  echo "soak: FAILED: $*" >&2
  echo "soak: files kept in $work" >&2
  exit 1
}

duration_s=$(awk -v h="$hours" 'BEGIN { printf "%d", h * 3600 }')
((duration_s >= 120)) || { echo "soak: HOURS must give at least 120 s of samples" >&2; exit 2; }

# IMU dropouts every ~30 min of sample time (from 5 min on), GNSS outages every ~2 h.
dropouts="" outages=""
for ((t = 300; t < duration_s - 60; t += 1200 + RANDOM % 1200)); do
  imu=$([[ $((RANDOM % 2)) -eq 0 ]] && echo a || echo b)
  dropouts+="${dropouts:+, }{imu: $imu, from_s: $t, duration_s: $((10 + RANDOM % 31))}"
done
for ((t = 600; t < duration_s - 60; t += 3600 + RANDOM % 7200)); do
  outages+="${outages:+, }[$t, $((t + 120 + RANDOM % 481))]"
done

domain=$((100 + 2 * ($$ % 50)))
config=$work/soak.yaml
sed -e "s|^  time_scale: .*|  time_scale: 0|" \
    -e "s|^  duration_s: .*|  duration_s: $duration_s|" \
    -e "s|^  dropouts: .*|  dropouts: [$dropouts]|" \
    -e "s|^  gnss_outages_s: .*|  gnss_outages_s: [$outages]|" \
    -e "s|^  domain_id: .*|  domain_id: $domain|" \
    -e "s|^  command_domain_id: .*|  command_domain_id: $((domain + 1))|" \
    -e "s|^  topic_prefix: .*|  topic_prefix: soak$$/|" \
    -e "s|^  shared_memory: .*|  shared_memory: off|" \
    -e "s|^  file: \"\" *# \"\" = \\\$STATE_DIRECTORY.*|  file: $work/learned.yaml|" \
    -e "s|^  save_interval_s: .*|  save_interval_s: 60|" \
    "$root/config/sim.yaml" >"$config"
grep -q "^  file: $work/learned.yaml" "$config" || fail "could not set state.file in $config"
"$root/tools/make-dds-certs.sh" "$work/dds-certs" >/dev/null || fail "could not make the DDS Security files in $work/dds-certs"
"$daemon" --check-config "$config" >/dev/null || fail "the edited config $config is refused"

start_daemon() {  # $1: log file
  env -u JOURNAL_STREAM -u NOTIFY_SOCKET "$daemon" --config "$config" >/dev/null 2>"$1" &
  pid=$!
}
wait_log() {  # $1 log, $2 text, $3 timeout s
  local until=$((SECONDS + $3))
  until grep -qsF -- "$2" "$1"; do
    kill -0 "$pid" 2>/dev/null || fail "twinspind ended before logging '$2' (see $1)"
    ((SECONDS < until)) || fail "no '$2' within $3 s (see $1)"
    sleep 0.05
  done
}
proc_sample() {  # rss_kB fds threads of $pid, or nothing when it is gone
  # A daemon that has just ended is a zombie until waited for: its status has no VmRSS line
  # and its fd/ and task/ cannot be listed. Neither is a failure: under set -e and pipefail a
  # false test or a failed find would end the script silently.
  local rss fds thr
  rss=$(awk '/^VmRSS:/ { print $2 }' "/proc/$pid/status" 2>/dev/null) || return 0
  [[ -n $rss ]] || return 0
  fds=$({ find "/proc/$pid/fd" -mindepth 1 -maxdepth 1 2>/dev/null || true; } | wc -l)
  thr=$({ find "/proc/$pid/task" -mindepth 1 -maxdepth 1 2>/dev/null || true; } | wc -l)
  ((fds > 0 && thr > 0)) || return 0  # ended between the reads
  echo "$SECONDS $rss $fds $thr"
}
saved_unix() { awk '/^saved_unix_s:/ { print $2 }' "$work/learned.yaml" 2>/dev/null || true; }

# ---- 1. soak -------------------------------------------------------------------------
rm -f "$work/learned.yaml" "$work/learned.yaml.tmp"
log=$work/soak.log
samples=$work/resources.txt
: >"$samples"
echo "soak: $hours h of samples ($duration_s s), $(grep -o 'imu:' <<<"$dropouts" | wc -l) IMU dropouts," \
  "$(grep -o '\[' <<<"$outages" | wc -l) GNSS outages; work dir $work"
t0=$SECONDS
start_daemon "$log"
wait_log "$log" "ready: sensors and filter running" 60
commands=(
  "mode alignment" "mode autonomous" "mode gnss-aided" "mode autonomous"
  "calibrate encoders --duration-s 60" "calibrate cancel" "status"
)
sent=0 next_cmd=$((SECONDS + 2))
mkdir -p "$work/ctl"
while kill -0 "$pid" 2>/dev/null; do
  proc_sample >>"$samples"
  if ((SECONDS >= next_cmd)); then
    cmd=${commands[RANDOM % ${#commands[@]}]}
    sent=$((sent + 1))
    # In the background, so the sampling stays regular; "rc alive" in ctl/N (alive: the
    # daemon still ran when the command gave up, so a missing reply is the daemon's).
    (
      rc=0
      # shellcheck disable=SC2086 # the command's words
      "$ctl" --config "$config" --timeout 20 $cmd >"$work/ctl/$sent.out" 2>&1 || rc=$?
      alive=0
      kill -0 "$pid" 2>/dev/null && alive=1
      echo "$rc $alive $cmd" >"$work/ctl/$sent.rc"
    ) &
    next_cmd=$((SECONDS + 1 + RANDOM % 3))
  fi
  sleep 0.5
done
rc=0
wait "$pid" || rc=$?
pid=""
wall=$((SECONDS - t0))
wait  # the commands still under way
[[ $rc -eq 0 ]] || fail "the soak run ended with exit $rc (see $log)"
shopt -s nullglob
rc_files=("$work"/ctl/*.rc)
shopt -u nullglob
((${#rc_files[@]} == sent)) || fail "$sent commands sent but ${#rc_files[@]} finished (see $work/ctl)"
unanswered=$(awk '$1 > 1 && $2 == 1' /dev/null "${rc_files[@]}" | wc -l)
refused=$(awk '$1 == 1' /dev/null "${rc_files[@]}" | wc -l)
grep -qF "the sensor backend has no more data: shutting down" "$log" || fail "the soak run did not reach the end of its data"
((unanswered == 0)) || fail "$unanswered of $sent commands got no reply: $(awk '$1 > 1 && $2 == 1' /dev/null "${rc_files[@]}" | head -3)"
# The last 2 s are the shutdown (threads ending): not judged.
n=$(($(wc -l <"$samples") - 4))
((n >= 10)) || fail "only $n resource samples: the run was too short to judge (use more HOURS)"
read -r base_rss base_fds base_thr < <(awk -v k=$((n / 5 + 1)) 'NR == k { print $2, $3, $4 }' "$samples")
read -r max_rss max_fds max_thr min_thr < <(awk -v k=$((n / 5 + 1)) -v n=$n 'NR >= k && NR <= n {
    if ($2 > r) r = $2; if ($3 > f) f = $3; if ($4 > t) t = $4; if (m == "" || $4 < m) m = $4 }
  END { print r, f, t, m }' "$samples")
last_thr=$(awk -v n=$n 'NR == n { print $4 }' "$samples")
first_rss=$(awk 'NR == 1 { print $2 }' "$samples")
last_rss=$(awk -v n=$n 'NR == n { print $2 }' "$samples")
saves=$(grep -c "saved to " "$log" || true)
echo "soak: ran $hours simulated hours in $wall s wall; $sent commands ($refused refused, $unanswered unanswered), $saves saves"
echo "soak: RSS kB first $first_rss, after warm-up $base_rss, max after $max_rss, last $last_rss ($( ((rss_check)) && echo "bound +8192" || echo "not judged: --no-rss-check"))"
echo "soak: fds after warm-up $base_fds, max $max_fds (bound +2); threads $base_thr, range $min_thr..$max_thr, last $last_thr (bound: +1, the security plugins' thread)"
((!rss_check || max_rss <= base_rss + 8192)) || fail "RSS grew from $base_rss kB to $max_rss kB"
((max_fds <= base_fds + 2)) || fail "open fds grew from $base_fds to $max_fds"
((max_thr <= base_thr + 1 && min_thr >= base_thr)) ||
  fail "threads changed from $base_thr to $min_thr..$max_thr (last $last_thr)"

# ---- 2. kill -9 at random points ------------------------------------------------------
[[ -f $work/learned.yaml ]] || fail "no state file after the soak run"
last_saved=$(saved_unix)
for ((k = 1; k <= kills; k++)); do
  klog=$work/kill-$k.log
  start_daemon "$klog"
  wait_log "$klog" "state: " 60
  grep -q "state: prior loaded from $work/learned.yaml" "$klog" ||
    fail "start $k did not load the state: $(grep 'state: ' "$klog" | head -1)"
  # One kill in four during the start (DDS set-up, threads starting), the rest 0-3 s
  # into the run (saves every 60 s of samples: some kills land in a write).
  if ((RANDOM % 4 != 0)); then
    wait_log "$klog" "ready: sensors and filter running" 60
    sleep "$((RANDOM % 3)).$((RANDOM % 10))"
  fi
  kill -KILL "$pid" 2>/dev/null || fail "twinspind ended by itself before kill $k (see $klog)"
  wait "$pid" 2>/dev/null || true
  pid=""
  now_saved=$(saved_unix)
  [[ -n $now_saved ]] || fail "after kill $k the state file has no saved_unix_s"
  awk -v a="$now_saved" -v b="$last_saved" 'BEGIN { exit !(a >= b) }' ||
    fail "after kill $k the state file went back (saved_unix_s $now_saved < $last_saved)"
  echo "soak: kill $k: $(grep -c 'saved to ' "$klog" || true) saves in that run, state file saved_unix_s $now_saved"
  last_saved=$now_saved
done
# The last kill's state loads too.
klog=$work/final.log
start_daemon "$klog"
wait_log "$klog" "ready: sensors and filter running" 60
grep -q "state: prior loaded from $work/learned.yaml" "$klog" ||
  fail "the start after the last kill did not load the state: $(grep 'state: ' "$klog" | head -1)"
kill -TERM "$pid"
rc=0
wait "$pid" || rc=$?
pid=""
[[ $rc -eq 0 ]] || fail "the final SIGTERM gave exit $rc (see $klog)"
echo "soak: passed: $hours simulated hours flat, $kills kills survived, the state loaded after each"
[[ -n $keep ]] || rm -rf "$work"
