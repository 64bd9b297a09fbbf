#!/usr/bin/env bash
# Long-time transport benchmark (issue 15): the indicator-dilution scenario on the 1 cm flow grid
# with the injection moved to t = 20 s (a periodic flow: J ~ 1e-3 by then), (1) coupled for 60
# cycles (the reference), (2) coupled for 20 cycles then 40 s of long-time replay, (3) coupled for
# 6 cycles (J < 0.05) then 4 h (14,400 s) of replay. Prints, per sampling site, the replay's
# first pass against the coupled run's: appearance, the fitted peak's time and value (the gamma
# variate's mode), the largest sample's value and time (times from the middle of the injection;
# the issue's criterion: within 2 %), and the 4 h replay's wall time against the issue's 30 s.
#   bench/transport_replay.sh
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${HEMOLOOP:-build/hemoloop}
PY=/usr/bin/python3
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
S=models/scenarios/indicator_dilution.json
"$PY" - "$S" "$OUT/late.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
s["add"]["solutes"][0]["sources"][0]["start_s"] = 20.0
for op in s["operations"]:
    if op["set"] == "run/cycles":
        op["value"] = 60
json.dump(s, open(sys.argv[2], "w"))
PY
"$BIN" run --scenario "$OUT/late.json" --out "$OUT/coupled" --dx 0.01 -q >/dev/null
"$BIN" run --scenario "$OUT/late.json" --out "$OUT/replay" --dx 0.01 -q --cycles 20 --transport-duration 40 >/dev/null
"$BIN" run --scenario "$S" --out "$OUT/hours" --dx 0.01 -q --cycles 6 --transport-duration 14400 >/dev/null
"$PY" - "$OUT" <<'PY'
import json, sys
d = sys.argv[1]
tr = lambda run: json.load(open(f"{d}/{run}/summary.json"))["transport"]
ref, rep, hours = tr("coupled"), tr("replay"), tr("hours")
inj = 20.5  # the middle of the 1 s injection from t = 20 s
print("long-time replay (20 coupled cycles + 40 s) against the coupled run (60 cycles), indicator dilution, 1 cm flow grid")
print(f"{'site':>12} {'appear t':>9} {'fit peak t':>11} {'fit peak c':>11} {'max c':>8} {'max t':>8}   (replay / coupled - 1)")
worst = 0.0
for site in ("pas", "aortic_root", "lv", "ra", "40_mid", "49_mid", "90_mid"):
    a, b = ref["solutes"]["indicator"]["sites"][site], rep["solutes"]["indicator"]["sites"][site]
    rel = lambda k, off=0.0: (b[k] - off) / (a[k] - off) - 1 if k in a and k in b else float("nan")
    row = [rel("appearance_s", inj), rel("fit_peak_s", inj), rel("fit_peak_c"), rel("peak_c"), rel("peak_s", inj)]
    # The peak time compared: the fitted first pass's where one is separated (a pulsating curve's
    # largest sample jumps between beats), else the largest sample's (the jugular: no first pass
    # falls to 40 % before the recirculation; it does not pulsate).
    fitted = "fit_peak_s" in a and "fit_peak_s" in b
    judged = [row[0], row[3], row[1] if fitted else row[4]] + ([row[2]] if fitted else [])
    worst = max(worst, *(abs(x) for x in judged))
    print(f"{site:>12} " + " ".join(f"{100 * x:+{w}.2f}%" for x, w in zip(row, (8, 10, 10, 7, 7))))
print(f"worst of appearance, peak value, peak time (fitted where separated) and fitted peak value: "
      f"{100 * worst:.2f} % (criterion 2 %)")
lt = hours["long_time"]
print(f"4 h replay: {lt['wall_seconds']:.1f} s wall ({lt['wall_seconds'] / 30:.2f} of the issue's 30 s), "
      f"{hours['control_volumes']} control volumes, step {lt['step_s'] * 1e3:g} ms, {lt['transport_steps']} finest "
      f"sub-steps, amount relative error {hours['solutes']['indicator']['mass_balance']['relative_error']:.1e}")
PY
