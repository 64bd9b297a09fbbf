#!/usr/bin/env bash
# A/B whole-run benchmark: two (or more) hemoloop binaries on the same model, alternated run by
# run so that a shared, loaded machine slows them alike. Per configuration (Δx, threads) and
# binary: the median over RUNS of summary.json's wall_seconds_per_cycle (--cycles 3), and the
# median CPU seconds per cycle, (perf task-clock of --cycles 3 − of --cycles 1) / 2, in which
# start-up and output writing cancel and which a loaded machine barely changes for 1 thread.
#   bench/ab_whole_body.sh MODEL RUNS BIN_A BIN_B [...]   (CONFIGS="0.001 1,0.007 1" to choose)
set -euo pipefail
MODEL=$1 RUNS=$2
shift 2
BINS=("$@")
command -v perf >/dev/null || { echo "ab_whole_body.sh: perf is missing"; exit 1; }
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
echo "uptime before: $(uptime)"
IFS=, read -ra CFGS <<<"${CONFIGS:-0.001 1,0.001 2,0.007 1,0.007 2}"
cpu() { perf stat -x, -e task-clock -o "$1.perf" "${@:2}" >/dev/null 2>&1; awk -F, '/task-clock/ {print $1 / 1000}' "$1.perf"; }
median() { sort -g | awk '{a[NR] = $1} END {printf "%.3f", (NR % 2 ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2)}'; }
for cfg in "${CFGS[@]}"; do
  read -r dx th <<<"$cfg"
  for r in $(seq "$RUNS"); do
    for b in "${!BINS[@]}"; do
      d="$OUT/b$b-$dx-$th-$r"
      c3=$(cpu "$d.3" "${BINS[$b]}" run "$MODEL" --dx "$dx" --out "$d" --cycles 3 --threads "$th" --checkpoint-every 0 -q)
      python3 -c "import json; print(json.load(open('$d/summary.json'))['wall_seconds_per_cycle'])" >"$d.wall"
      rm -rf "$d"
      c1=$(cpu "$d.1" "${BINS[$b]}" run "$MODEL" --dx "$dx" --out "$d" --cycles 1 --threads "$th" --checkpoint-every 0 -q)
      rm -rf "$d"
      python3 -c "print(($c3 - $c1) / 2)" >"$d.cpu"
    done
  done
  line="dx=$dx threads=$th:"
  for b in "${!BINS[@]}"; do
    line="$line | ${BINS[$b]}: wall $(cat "$OUT"/b$b-$dx-$th-*.wall | median) cpu $(cat "$OUT"/b$b-$dx-$th-*.cpu | median)"
  done
  echo "$line"
done
echo "uptime after: $(uptime)"
