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
# kill_after_rows PID DIR ROWS [FILE [SECONDS]]: SIGKILLs the run PID once DIR/FILE
# (default trace.csv) has ROWS lines (header included), or after SECONDS (default 4).
kill_after_rows() {
  local pid=$1 dir=$2 rows=$3 file=${4:-trace.csv} seconds=${5:-4}
  for _ in $(seq 1 $((100 * seconds))); do
    [ -f "$dir/$file" ] && [ "$(wc -l <"$dir/$file")" -ge "$rows" ] && break
    sleep 0.01
  done
  kill -9 "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null
}
# same_outputs A B: every file of run folder A (subfolders included) equals B's byte for
# byte, except the timing fields, which are dropped before comparing: the `seconds` column
# of trace.csv, moduli.csv and stress_strain.csv; summary.json's `wall_seconds`,
# `rigidity.seconds` and each rung's `seconds`; checkpoint.json's `progress.wall_seconds`
# and the `seconds` of each trace, moduli and rung row. Prints the first difference and
# fails when one is found.
same_outputs() {
  python3 - "$1" "$2" <<'PY'
import json, os, sys
a, b = sys.argv[1], sys.argv[2]
def files(root):
    return {os.path.relpath(os.path.join(d, f), root) for d, _, fs in os.walk(root) for f in fs}
names = sorted(files(a) | files(b))
def drop_seconds(rows):
    for row in rows:
        row.pop("seconds", None)
def timeless(name, text):
    if name in ("trace.csv", "moduli.csv", "stress_strain.csv"):
        return "\n".join(line.rsplit(",", 1)[0] for line in text.splitlines())
    if name == "summary.json":
        j = json.loads(text)
        j.pop("wall_seconds", None)
        if isinstance(j.get("rigidity"), dict):
            j["rigidity"].pop("seconds", None)
        drop_seconds(j.get("rungs", []))
        return json.dumps(j, sort_keys=True)
    if name == "checkpoint.json":
        j = json.loads(text)
        j["progress"].pop("wall_seconds", None)
        for key in ("trace", "moduli", "rungs"):
            drop_seconds(j["progress"].get(key, []))
        return json.dumps(j, sort_keys=True)
    return text
bad = []
for name in names:
    pa, pb = os.path.join(a, name), os.path.join(b, name)
    if not (os.path.isfile(pa) and os.path.isfile(pb)):
        bad.append(f"{name} only in one folder")
        continue
    ta, tb = timeless(name, open(pa).read()), timeless(name, open(pb).read())
    if ta != tb:
        k = next(i for i in range(min(len(ta), len(tb)) + 1) if ta[i:i + 1] != tb[i:i + 1])
        bad.append(f"{name} differs at character {k}: ...{ta[max(0, k - 40):k + 40]!r} vs ...{tb[max(0, k - 40):k + 40]!r}")
if bad:
    print("\n".join(bad))
    sys.exit(1)
PY
}
