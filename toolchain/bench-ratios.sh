#!/usr/bin/env bash
# Runs marca-bench's paired benchmarks (each next to its named peer, in the same
# binary and the same run) with repetitions, and prints medians and ratios:
#   AclRing vs BoostSpsc (ring throughput and round trip, AclMessage payload)
#   AclParse vs NlohmannParse (the same message as FIPA text and as JSON)
#   Planner/Ours vs Planner/BoostAStar (A* on the same 4 M-cell grid; Boost.Graph's astar_search)
# Usage: toolchain/bench-ratios.sh [--bench PATH] [--repetitions N] [--filter REGEX]
set -euo pipefail
cd "$(dirname "$0")/.."
BENCH=build/default/bin/marca-bench
REPS=5
FILTER='AclRing|BoostSpsc|AclParse|NlohmannParse|Planner/(Ours|BoostAStar|Deployed)'
while (($#)); do
  case "$1" in
    --bench) BENCH="$2"; shift 2 ;;
    --repetitions) REPS="$2"; shift 2 ;;
    --filter) FILTER="$2"; shift 2 ;;
    -h|--help) sed -n '2,7p' "$0"; exit 0 ;;
    *) echo "bench-ratios.sh: unknown argument '$1' (try --help)" >&2; exit 2 ;;
  esac
done
[[ -x "$BENCH" ]] || { echo "bench-ratios.sh: $BENCH not built (cmake --build --preset default --target marca-bench)" >&2; exit 2; }
out=$(mktemp)
trap 'rm -f "$out"' EXIT
echo "running $BENCH --benchmark_filter='$FILTER' x$REPS (medians; this takes a minute)" >&2
"$BENCH" --benchmark_filter="$FILTER" --benchmark_repetitions="$REPS" \
  --benchmark_report_aggregates_only=true --benchmark_format=json >"$out"
python3 - "$out" <<'PY'
import json, sys
runs = json.load(open(sys.argv[1]))["benchmarks"]
med = {}
one = not any(b.get("aggregate_name") for b in runs)  # --repetitions 1: the single runs
for b in runs:
    if b.get("aggregate_name") != "median" and not (one and b.get("run_type") == "iteration"):
        continue
    name = b["run_name"].split("/min_time")[0].split("/real_time")[0]
    med[name] = b
pairs = [("AclRing", "BoostSpsc", "higher is better for throughput, lower for round trip"),
         ("AclParse", "NlohmannParse", "messages per second, higher is better"),
         ("Planner/Ours", "Planner/BoostAStar", "time of one search")]
print(f"{'benchmark':34} {'ours':>14} {'peer':>14} {'ratio':>7}")
for ours, peer, _ in pairs:
    for name, b in sorted(med.items()):
        if not name.startswith(ours + "/"):
            continue
        other = med.get(peer + name[len(ours):])
        if other is None:
            continue
        if "RoundTrip" in name or name.startswith("Planner/"):
            a, p = b["real_time"], other["real_time"]
            unit = b.get("time_unit", "ns")
            print(f"{name:34} {a:11.1f} {unit:2} {p:11.1f} {unit:2} {a / p:6.2f}x  (time: <= 1.0 is as fast or faster)")
        else:
            a, p = b["items_per_second"], other["items_per_second"]
            print(f"{name:34} {a/1e6:10.2f} M/s {p/1e6:10.2f} M/s {a / p:6.2f}x")
for name, b in sorted(med.items()):
    if name.startswith("Planner/Deployed/"):
        t = b["real_time"]
        print(f"{name:34} {t:11.1f} {b.get('time_unit', 'ms'):2}  (the chair's 10 cm costmap of the same 4 M-cell map; budget 100 ms)")
PY
