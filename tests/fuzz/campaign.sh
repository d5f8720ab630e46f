#!/usr/bin/env bash
# A fuzz campaign over the libFuzzer targets of tests/fuzz, with a ledger of
# what it did per target: runs, executions, CPU seconds, coverage and
# artifacts (crash-, leak-, timeout-, oom-, slow-unit- inputs).
#
# usage: tests/fuzz/campaign.sh [-d DIR] [-b BIN] SECONDS TARGET...
#          runs each target in turn for SECONDS of wall time (restarted after a
#          finding, so that one crash does not end the budget), at nice 15;
#          new inputs go to DIR/TARGET, findings to DIR/art/TARGET
#        tests/fuzz/campaign.sh [-d DIR] --stats
#          one line per target run so far in DIR (CPU seconds from DIR/TARGET.time)
# DIR defaults to build-fuzz/campaign, BIN (the fuzz binaries) to build-fuzz/bin.
# Build the binaries first (README, "Fuzzing and sanitizers"). CPU time is
# counted when a fuzzer exits: stop a campaign with SIGINT to its process group
# (Ctrl-C; kill -INT -- -PID when started with setsid), which lets libFuzzer
# print its final statistics; never with SIGSTOP, which turns the pause into
# false timeouts.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
dir="$root/build-fuzz/campaign"
bin="$root/build-fuzz/bin"
while [ $# -gt 0 ]; do
  case "$1" in
    -d) dir="$(mkdir -p "$2" && cd "$2" && pwd)"; shift 2 ;;
    -b) bin="$(cd "$2" && pwd)"; shift 2 ;;
    *) break ;;
  esac
done
mkdir -p "$dir"
# A session started with setsid has its own autogroup, where nice does not
# count against other sessions: lower the group itself (Linux; best effort).
echo 19 > /proc/self/autogroup 2>/dev/null || true

stats() {
  printf "%-11s %5s %13s %9s %7s %7s %16s %s\n" target runs executions cpu_s cov ft corpus artifacts
  for log in "$dir"/*.log; do
    [ -e "$log" ] || continue
    t="$(basename "$log" .log)"
    runs=$(grep -c "^=== $t run" "$log" || true)
    [ "$runs" -gt 0 ] || continue  # not a campaign log
    ex=$({ grep -h 'stat::number_of_executed_units' "$log" || true; } | awk '{s += $2} END {print s + 0}')
    cpu=$(awk '/^CPUTIME/ {s += $3 + $5} END {printf "%.0f", s}' "$dir/$t.time" 2>/dev/null || echo 0)
    last=$({ grep -h -E '^#[0-9]+.*(DONE|REDUCE|NEW|pulse)' "$log" || true; } | tail -1)
    cov=$(echo "$last" | sed -n 's/.*cov: \([0-9]*\).*/\1/p')
    ft=$(echo "$last" | sed -n 's/.*ft: \([0-9]*\).*/\1/p')
    corp=$(echo "$last" | sed -n 's/.*corp: \([^ ]*\).*/\1/p')
    art=$(find "$dir/art/$t" -type f 2>/dev/null | wc -l)
    printf "%-11s %5s %13s %9s %7s %7s %16s %s\n" "$t" "$runs" "$ex" "$cpu" "${cov:--}" "${ft:--}" "${corp:--}" "$art"
  done
}

if [ "${1:-}" = "--stats" ]; then
  stats
  exit 0
fi
[ $# -ge 2 ] || { sed -n '6,12p' "$0" >&2; exit 2; }
budget=$1
shift
case "$budget" in '' | *[!0-9]*) echo "campaign.sh: SECONDS must be a whole number, not '$budget'" >&2; exit 2 ;; esac
for t in "$@"; do
  [ -x "$bin/fuzz_$t" ] || { echo "campaign.sh: $bin/fuzz_$t is not built" >&2; exit 2; }
  [ -d "$root/tests/fuzz/corpus/$t" ] || { echo "campaign.sh: no corpus tests/fuzz/corpus/$t" >&2; exit 2; }
done
# SIGINT or SIGTERM to the process group (Ctrl-C, or kill -INT -- -PGID) also
# reaches the fuzzer, which prints its statistics and exits; the run's CPU time
# is then recorded and the campaign ends.
stop=0
trap 'stop=1' INT TERM
for t in "$@"; do
  [ "$stop" = 0 ] || break
  mkdir -p "$dir/$t" "$dir/art/$t"
  end=$(($(date +%s) + budget))
  run=0
  while :; do
    left=$((end - $(date +%s)))
    [ "$left" -le 5 ] && break
    run=$((run + 1))
    echo "=== $t run $run $(date -u +%FT%TZ) left $left s" >> "$dir/$t.log"
    # bash's time keyword reports the user and system CPU time of the fuzzer.
    rc=0
    TIMEFORMAT="CPUTIME user %U sys %S wall %R"
    { time nice -n 15 "$bin/fuzz_$t" -max_total_time="$left" -timeout=10 -rss_limit_mb=2048 \
        -malloc_limit_mb=1536 -print_final_stats=1 -artifact_prefix="$dir/art/$t/" \
        "$dir/$t" "$root/tests/fuzz/corpus/$t" >> "$dir/$t.log" 2>&1 || rc=$?; } 2>> "$dir/$t.time"
    echo "=== exit $rc" >> "$dir/$t.log"
    # libFuzzer exits with 72 (-interrupted_exitcode) when SIGINT or SIGTERM
    # stopped it; bash then does not run the trap itself.
    [ "$rc" = 72 ] && stop=1
    [ "$stop" = 0 ] || break
  done
done
stats
