#!/usr/bin/env bash
# Whole-run benchmark: the built-in whole-body model for a fixed number of cycles with 1 and 2
# threads, 3 runs each, with the model's time stepping (local) and, for comparison in the same
# run, the global step. Prints grid nodes, time steps per cycle, median wall seconds per cycle,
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

# One line of JSON per configuration: stepping, threads, median wall s/cycle, max RSS kB, summary.
results="$OUT/results.jsonl"
for stepping in local global; do
  for threads in 1 2; do
    secs=()
    rss=0
    for run in $(seq "$RUNS"); do
      d="$OUT/$stepping-t$threads-r$run"
      /usr/bin/time -f "%M" -o "$d.rss" "$BIN" run --out "$d" --cycles "$CYCLES" --threads "$threads" \
        --time-stepping "$stepping" --checkpoint-every 0 -q >/dev/null
      secs+=("$(python3 -c "import json;print(json.load(open('$d/summary.json'))['wall_seconds_per_cycle'])")")
      r=$(tail -n 1 "$d.rss"); [ "$r" -gt "$rss" ] && rss=$r
    done
    med=$(printf '%s\n' "${secs[@]}" | sort -g | awk '{a[NR]=$1} END {print (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2)}')
    echo "{\"stepping\": \"$stepping\", \"threads\": $threads, \"median\": $med, \"rss_kb\": $rss, \"summary\": \"$d/summary.json\"}" >>"$results"
  done
done
# The default run from its default start to J < tolerance, 2 threads (wall of the whole command,
# outputs included, and of the simulation proper).
start=$(date +%s.%N)
"$BIN" run --out "$OUT/periodic" --threads 2 -q >/dev/null
echo "{\"periodic_command_s\": $(python3 -c "print($(date +%s.%N) - $start)")}" >"$OUT/periodic.json"
python3 - "$results" "$CYCLES" "$RUNS" "$OUT/periodic.json" "$OUT/periodic/summary.json" <<'PY'
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
cycles, runs = sys.argv[2], sys.argv[3]
print(f"whole-body model, {cycles} cycles per run, median of {runs} runs, wall seconds of the simulation proper")
by = {(r["stepping"], r["threads"]): r for r in rows}
for stepping in ("local", "global"):
    s = json.load(open(by[(stepping, 1)]["summary"]))
    nodes = s["grid_nodes"]
    steps = s["time_steps"] / s["cycles"]
    updates = s["node_updates"] / s["cycles"]
    tag = " (the model's)" if stepping == "local" else ""
    print(f"{stepping} time stepping{tag}")
    print(f"  grid nodes               {nodes}")
    print(f"  time steps per cycle     {steps:.0f} at the finest vessel (dt = {s['time_step_s']:.3g} s); "
          f"node updates per cycle {updates / 1e6:.1f} M = {updates / nodes:.0f} steps per node on average")
    for t in (1, 2):
        m = by[(stepping, t)]["median"]
        print(f"  {t} thread{'s' if t > 1 else ' '}: {m:.3f} s wall per cycle, {updates / m / 1e6:.1f} M node-updates/s")
    m1, m2 = by[(stepping, 1)]["median"], by[(stepping, 2)]["median"]
    print(f"  parallel efficiency 1->2 threads  {m1 / (2 * m2) * 100:.0f} %")
    r1, r2 = by[(stepping, 1)]["rss_kb"], by[(stepping, 2)]["rss_kb"]
    print(f"  peak resident memory     {max(r1, r2) / 1024:.0f} MB (1 thread {r1 / 1024:.0f}, 2 threads {r2 / 1024:.0f})")
l2, g2 = by[("local", 2)]["median"], by[("global", 2)]["median"]
print(f"local vs global time stepping, 2 threads: {g2 / l2:.2f}x faster")
cmd = json.load(open(sys.argv[4]))["periodic_command_s"]
p = json.load(open(sys.argv[5]))
J = ", ".join(f"{j:.3f}" for j in p["J"])
print(f"default run to the periodic state, 2 threads: {p['cycles']} cycles (J = {J}), "
      f"{p['wall_seconds']:.2f} s simulating, {cmd:.2f} s for the whole command")
PY
