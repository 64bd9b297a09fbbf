#!/usr/bin/env bash
# Whole-run benchmark: the built-in whole-body model for a fixed number of cycles with 1 and 2
# threads, 3 runs each; prints grid nodes, time steps per cycle, median wall seconds per cycle,
# node-updates per second, parallel efficiency 1 -> 2 threads, peak resident memory.
#   bench/whole_body.sh [CYCLES=3] [RUNS=3]
set -euo pipefail
cd "$(dirname "$0")/.."
CYCLES=${1:-3}
RUNS=${2:-3}
BIN=${HEMOLOOP:-build/hemoloop}
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
[ -x /usr/bin/time ] || { echo "whole_body.sh: /usr/bin/time is missing (Debian package 'time'; scripts/install-deps.sh)"; exit 1; }

declare -A MED RSS
for threads in 1 2; do
  secs=()
  rss=0
  for run in $(seq "$RUNS"); do
    d="$OUT/t$threads-r$run"
    /usr/bin/time -f "%M" -o "$d.rss" "$BIN" run --out "$d" --cycles "$CYCLES" --threads "$threads" -q >/dev/null
    secs+=("$(python3 -c "import json;print(json.load(open('$d/summary.json'))['wall_seconds_per_cycle'])")")
    r=$(tail -n 1 "$d.rss"); [ "$r" -gt "$rss" ] && rss=$r
  done
  MED[$threads]=$(printf '%s\n' "${secs[@]}" | sort -g | awk '{a[NR]=$1} END {print (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2)}')
  RSS[$threads]=$rss
  LAST=$d
done
python3 - "$LAST/summary.json" "${MED[1]}" "${MED[2]}" "${RSS[1]}" "${RSS[2]}" "$CYCLES" "$RUNS" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
m1, m2, r1, r2, cycles, runs = float(sys.argv[2]), float(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5]), sys.argv[6], sys.argv[7]
steps = s["time_steps"] / s["cycles"]
nodes = s["grid_nodes"]
print(f"whole-body model, {cycles} cycles per run, median of {runs} runs")
print(f"  grid nodes               {nodes}")
print(f"  time steps per cycle     {steps:.0f}  (dt = {s['time_step_s']:.3g} s)")
for t, m in ((1, m1), (2, m2)):
    print(f"  {t} thread{'s' if t > 1 else ' '}: {m:.3f} s wall per cycle, {nodes * steps / m / 1e6:.1f} M node-updates/s")
print(f"  parallel efficiency 1->2 threads  {m1 / (2 * m2) * 100:.0f} %")
print(f"  peak resident memory     {max(r1, r2) / 1024:.0f} MB (1 thread {r1 / 1024:.0f}, 2 threads {r2 / 1024:.0f})")
PY
