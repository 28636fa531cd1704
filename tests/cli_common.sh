# Shared by the CLI test scripts (sourced): a scratch folder removed on exit, and pass/fail
# counters reported by `finish`.
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
passes=0
pass() { passes=$((passes + 1)); }
fail() { echo "FAIL: $*" >&2; failures=$((failures + 1)); }
finish() {
  echo "$1: $passes passed, $failures failed"
  [ "$failures" -eq 0 ]
}
# SIGKILLs the run PID once DIR/trace.csv has ROWS lines (header included), or after 4 s.
kill_after_rows() {
  local pid=$1 dir=$2 rows=$3
  for _ in $(seq 1 400); do
    [ -f "$dir/trace.csv" ] && [ "$(wc -l <"$dir/trace.csv")" -ge "$rows" ] && break
    sleep 0.01
  done
  kill -9 "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null
}
