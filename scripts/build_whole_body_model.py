#!/usr/bin/env python3
"""Build hemoloop's built-in whole-body model (models/whole_body.json) from the parameter data.

The data (data/whole_body: vessels.csv, topology.csv, microvasculature.csv, heart.json and their
README) is kept as delivered and carries every number with its source. This script only re-expresses it
in the model-file format of docs/model-format.md (units cm + mmHg), adds the run/numerics
settings and a schematic body map (layout), validates the network, and writes the file.

Nothing here changes a number of the data, except the entries of OVERRIDES below:
each override names the value it replaces and the evidence for it, and is listed in the output's
metadata.overrides. Standard library only; the output is deterministic.

Usage: python3 scripts/build_whole_body_model.py [--data DIR] [--out FILE]
"""

import argparse
import math
import csv
import hashlib
import json
import os
import sys
from decimal import Decimal, getcontext

SCRIPT = "scripts/build_whole_body_model.py"
REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DEFAULT_DATA = os.path.join(REPO, "data", "whole_body")
DEFAULT_OUT = os.path.join(REPO, "models", "whole_body.json")
DATA_FILES = ["README.md", "vessels.csv", "topology.csv", "microvasculature.csv", "heart.json"]

# ---------------------------------------------------------------------------------------------
# Unit conversion (docs/numerics.md §2): 1 mmHg = 133.322 Pa, 1 ml = 1e-6 m^3. Lengths in the CSVs are
# already cm, pressures mmHg, wave speeds cm/s; only the SI columns / heart.json are converted.
# ---------------------------------------------------------------------------------------------
# Conversions are done in decimal arithmetic on the values as written in the data, then rounded
# once to the nearest double: 5e-5 m^3 becomes 50 ml, not 50.00000000000001.
getcontext().prec = 40
_MMHG = Decimal("133.322")
_ML = Decimal("1e-6")


def D(v):
    return v if isinstance(v, Decimal) else Decimal(repr(v)) if isinstance(v, float) else Decimal(str(v))


def R_si(v):    # Pa s/m^3 -> mmHg s/ml   (also L: Pa s^2/m^3 -> mmHg s^2/ml, E: Pa/m^3 -> mmHg/ml, S_v)
    return float(D(v) * _ML / _MMHG)


def C_si(v):    # m^3/Pa -> ml/mmHg
    return float(D(v) * _MMHG / _ML)


def B_si(v):    # Pa s^2/m^6 -> mmHg s^2/ml^2
    return float(D(v) * _ML * _ML / _MMHG)


def V_si(v):    # m^3 -> ml
    return float(D(v) / _ML)


# ---------------------------------------------------------------------------------------------
# Overrides: {"<json path in the output model>": {"value": <new, in model units>, "evidence": "...",
#              "source": "<published source>"}}, e.g. "beds/M4/arterioles/R", "vessels/99/P0".
# A value may be a function (model, node, data_value) -> new value, for values derived from other
# overridden ones (a wave speed from a new radius); overrides apply in the order listed here, each
# is recorded with the value it replaces in the output's metadata.overrides, and the data files
# keep their values (data/whole_body/README.md, "What the generator overrides"). Evidence and
# measurements: docs/physiology.md. (R_pcp = 1.0e7 Pa s/m^3 is already in heart.json, with its
# evidence; it is carried as a note, not overridden here.)
# ---------------------------------------------------------------------------------------------
_HEPATIC_EVIDENCE = (
    "vessels.csv gives both lumped hepatic veins r = 0.40-0.45 cm (A0 = 0.50-0.64 cm^2), 'estimated from anatomy'. "
    "Vessel 65 alone drains liver II (18 of the liver's 23.5 ml/s, 77 %), i.e. it stands for at least two of the three "
    "hepatic veins; with the data's radius the whole-body 1D run chokes it: in diastole its flow surges to >60 ml/s, "
    "u/c reaches 0.9 at J35 and the junction has no subcritical solution (t = 0.73 s from the rest start, 2.8 s from "
    "the steady start; hemoloop run, this model, before this override). r = 0.60-0.65 cm (A0 = 1.13-1.33 cm^2, "
    "matching hepatic vein III's 0.6-0.65 cm into which both drain, and the cross-section of two ~1.2 cm veins) "
    "runs to the periodic state in 7 cycles. 64 gets the same radius as its twin in the lumped model.")
_HEPATIC_SOURCE = "this data set's hepatic vein III (vessels.csv id 77, r = 0.60-0.65 cm), into which both drain"
OVERRIDES = {
    "vessels/65/radius_in": {"value": 0.6, "evidence": _HEPATIC_EVIDENCE, "source": _HEPATIC_SOURCE},
    "vessels/65/radius_out": {"value": 0.65, "evidence": _HEPATIC_EVIDENCE, "source": _HEPATIC_SOURCE},
    "vessels/64/radius_in": {"value": 0.6, "evidence": _HEPATIC_EVIDENCE, "source": _HEPATIC_SOURCE},
    "vessels/64/radius_out": {"value": 0.65, "evidence": _HEPATIC_EVIDENCE, "source": _HEPATIC_SOURCE},
}

# Issue 14 (docs/physiology.md, sections 2-3): the abdominal, leg and forearm arteries at the radii of
# pwdb's baseline subject. The data divided pwdb's radii by sqrt(1.5) ("because that file scales them
# up"), but pwdb's 25-year-old baseline uses them as listed ("Mynard2015 * sqrt(1.5)" in the file's
# radius columns, sources/pwdb_116_artery_model.txt): the data's abdominal aorta I started at
# 0.61 cm below a thoracic aorta II ending at 0.71 cm (Alastruey 2007), a step and a 4x area loss
# along the aorta (ADAN56: 0.75 -> 0.59 cm over the same stretch, tests/data/boileau2015/adan56).
SQRT_1_5 = math.sqrt(1.5)
PWDB_SCALED = [str(i) for i in range(34, 59)] + ["100", "101", "102", "103"]
_RADII_SOURCE = ("Charlton et al. 2019, Am J Physiol Heart Circ Physiol 317:H1062 (pwdb), baseline subject: "
                 "peterhcharlton/pwdb@5a0d4727 pwdb_v0.1/Input Data/116_artery_model.txt, radii 'Mynard2015 * sqrt(1.5)' "
                 "as listed (Mynard & Smolich 2015 geometry)")
_RADII_EVIDENCE = (
    "Radius as in pwdb's baseline (data value x sqrt(1.5), undoing the data's division). With the data's radii the "
    "aorta narrows from 0.71 cm (thoracic aorta II outlet) to 0.61 cm (abdominal aorta I) in one step and to 0.50 cm "
    "at the aortic bifurcation, and the systolic pressure rises from 122 (aortic root) to 169 (common iliac), 174 "
    "(femoral), 162 (brachial, the forearm arteries are of this set) mmHg; with pwdb's radii (and the wave speed and "
    "bed inlet resistances that follow) 123 -> 149, 155, 139 mmHg (hemoloop run, docs/physiology.md table 2).")
_C0_EVIDENCE = ("Wave speed c0 = Mynard & Smolich's law at the vessel's new mean radius, as the data computes it for "
                "every artery of this set (data README, 'Arterial wave speed'; vessels.csv wave_speed_cm_s).")
_C0_SOURCE = ("Mynard & Smolich 2015, Ann Biomed Eng 43:1443: c0^2 = 2/(3 rho) (k1 exp(k2 r0) + k3), k1 = 3.0e6 "
              "g/(s^2 cm), k2 = -9.0 /cm, k3 = 33.7e4 g/(s^2 cm)")
_RIN_EVIDENCE = ("Bed inlet resistance re-matched to the feeding artery's new characteristic impedance rho c0/A0 at its "
                 "outlet, at most half of R_in + R_al, the arterioles' R taking the rest so that the bed's total "
                 "resistance is the data's (the data README's rule for R_in, 'Beds').")
_RIN_SOURCE = "data/whole_body/README.md 'Beds' (R_in = rho c0/A0 of the feeding vessel, as R1 of a Windkessel; Alastruey et al. 2008)"
RHO_CGS = 1.05  # g/cm^3 (blood density 1050 kg/m^3)
_DYN_PER_MMHG_ML = 1333.22  # dyn s/cm^5 per mmHg s/ml


def mynard_c0(r_cm):
    """Mynard & Smolich 2015's empirical wave speed [cm/s] at radius r0 [cm] (data README)."""
    return math.sqrt(2.0 / (3.0 * RHO_CGS) * (3.0e6 * math.exp(-9.0 * r_cm) + 33.7e4))


def _vessel(model, vid):
    return next(v for v in model["vessels"] if v["id"] == vid)


def _matched_r_in(model, bed):
    v = _vessel(model, bed["artery"])
    z = RHO_CGS * v["wave_speed"] / (math.pi * v["radius_out"] ** 2) / _DYN_PER_MMHG_ML  # mmHg s/ml
    return min(z, 0.5 * (bed["R_in"] + bed["arterioles"]["R"]))


def add_pwdb_radii_overrides(overrides, micro_rows):
    for vid in PWDB_SCALED:
        for end in ("radius_in", "radius_out"):
            overrides[f"vessels/{vid}/{end}"] = {"value": lambda m, node, old: old * SQRT_1_5,
                                                 "evidence": _RADII_EVIDENCE, "source": _RADII_SOURCE}
        overrides[f"vessels/{vid}/wave_speed"] = {
            "value": lambda m, node, old: mynard_c0(0.5 * (node["radius_in"] + node["radius_out"])),
            "evidence": _C0_EVIDENCE, "source": _C0_SOURCE}
    total = {}  # bed -> (R_in + R_al of the data, matched R_in): R_in first, then R_al takes the rest
    for r in micro_rows:
        if r["upstream_id"] in PWDB_SCALED:
            b = r["model_id"]

            def r_in(m, node, old, b=b):
                total[b] = (old + node["arterioles"]["R"], _matched_r_in(m, node))
                return total[b][1]

            overrides[f"beds/{b}/R_in"] = {"value": r_in, "evidence": _RIN_EVIDENCE, "source": _RIN_SOURCE}
            overrides[f"beds/{b}/arterioles/R"] = {"value": lambda m, node, old, b=b: total[b][0] - total[b][1],
                                                   "evidence": _RIN_EVIDENCE, "source": _RIN_SOURCE}


# The pelvis (docs/physiology.md, section 3). Liu & Suito's network has no internal iliac arteries:
# the common iliac (38/39, common + external iliac in one segment) feeds the deep femoral (48/53)
# and femoral (49/52) directly, and the deep femoral bed (M17/M20, 5 of the leg's 7.7 ml/s) is the
# only bed the pelvic flow can take. With the deep femoral's own radius the leg's arteries at J19
# present half the admittance A/(rho c0) of the common iliac's inlet: the forward wave grows along
# the iliac as in a closed taper (Green's law, P ~ sqrt(Z)) and the femoral/tibial systolic
# pressures reach 155/168 mmHg. The deep femoral segment therefore gets the radius whose admittance
# (Mynard's c0 law) equals that of pwdb's deep femoral plus internal iliac at the same levels.
_PELVIS_RADII = {"radius_in": (0.1837, 0.3226), "radius_out": (0.1527, 0.3226)}  # cm: pwdb seg 53/47 ends, seg 51/45
_PELVIS_SOURCE = ("Charlton et al. 2019 (pwdb) baseline, sources/pwdb_116_artery_model.txt: deep femoral r = 0.1837 -> "
                  "0.1527 cm (segments 53/47), internal iliac r = 0.3226 cm (segments 51/45); admittance A/(rho c0) with "
                  "Mynard & Smolich 2015's c0 law")
_PELVIS_EVIDENCE = (
    "Deep femoral artery standing for deep femoral + internal iliac (absent from the network): the radius whose "
    "admittance A/(rho c0) equals the sum of the two arteries' in pwdb's baseline. With the deep femoral's own radius "
    "(after pwdb's radii) the systolic pressure rises from 123 (aortic root) to 149 (common iliac), 155 (femoral), "
    "168 (posterior tibial) mmHg; with this radius 142, 141, 147 (hemoloop run, docs/physiology.md table 2; ADAN56, "
    "which has internal iliacs: 125, 132-144, 147).")


def equivalent_radius(radii_cm):
    """Radius r with pi r^2 / c0(r) = sum of pi r_i^2 / c0(r_i), c0 by Mynard's law (bisection)."""
    y = sum(math.pi * r * r / mynard_c0(r) for r in radii_cm)
    lo, hi = 0.01, 2.0
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if math.pi * mid * mid / mynard_c0(mid) < y else (lo, mid)
    return 0.5 * (lo + hi)


def add_pelvis_overrides(overrides):
    for vid in ("48", "53"):
        for end, radii in _PELVIS_RADII.items():
            overrides[f"vessels/{vid}/{end}"] = {"value": equivalent_radius(radii), "evidence": _PELVIS_EVIDENCE,
                                                 "source": _PELVIS_SOURCE}


# The ejection (docs/physiology.md, section 3): with the CellML heart's ventricular contraction time
# tau_vcp = 0.30 s the aortic valve is open for 0.23 s and the peak aortic flow is 775 ml/s for an
# 80 ml stroke.
_TAU_VCP_EVIDENCE = (
    "Ventricular contraction time 0.30 -> 0.45 s. With 0.30 s (and the radii and pelvis above) the LV ejection time "
    "is 0.225 s and the ascending aorta's peak flow 743 ml/s for an 81 ml stroke; 0.36 / 0.40 / 0.42 / 0.45 / 0.48 s "
    "give 0.248 / 0.267 / 0.279 / 0.328 / 0.348 s and 653 / 602 / 578 / 543 / 512 ml/s, CO 4.7-4.9 L/min "
    "throughout (hemoloop run, docs/physiology.md table 2). Weissler's systolic time intervals give LVET = 413 - 1.7 "
    "HR = 311 ms at 60/min; 0.45 s is the one value tried with both the peak flow in 350-550 ml/s and LVET in "
    "0.26-0.34 s.")
_TAU_VCP_SOURCE = ("Weissler AM, Harris WS, Schoenfeld CD. Systolic time intervals in heart failure in man. "
                   "Circulation 1968;37:149-159 (LVET, QS2 regressions on heart rate, men)")


def add_heart_overrides(overrides):
    overrides["heart/activation/tau_vcp_s"] = {"value": 0.45, "evidence": _TAU_VCP_EVIDENCE, "source": _TAU_VCP_SOURCE}


def _bed(model, bid):
    return next(b for b in model["beds"] if b["id"] == bid)


# heart.json's pulmonary inertances of 1e-12 Pa s^2/m^3 are the CellML source's sentinel for
# "no inertance" (heart.json pulmonary._notes: "L = 1e-12 in the source means 'no inertance'
# (treat those flows algebraically: Q = dP/R)"). Such links get no "L" (format: L optional,
# absent = resistive) rather than 7.5e-21 mmHg s^2/ml, which would be an absurdly stiff ODE.
NO_INERTANCE_SENTINEL_SI = 1e-12

# Where the summary reads the clinician's measures (docs/model-format.md "clinical_sites";
# docs/physiology.md): the arteries and sites at which the clinical measurement is taken.
CLINICAL_SITES = {
    "_notes": "Sites of the clinical measures in summary.json (docs/physiology.md). Brachial: the outlet of vessel 15 "
              "(Alastruey et al. 2007's '15-R-brachial', subclavian + axillary + brachial in one segment), i.e. the "
              "brachial artery at the elbow, under a cuff's stethoscope. Radial: the outlet of vessel 40, the wrist "
              "(tonometry). Carotid: the midpoint of the right common carotid (6); femoral: the inlet of the right "
              "femoral artery (49), the groin: carotid-femoral PWV as Sphygmocor measures it, foot to foot, over the "
              "path-length difference (Reference Values for Arterial Stiffness' Collaboration 2010). Supraceliac aorta: "
              "thoracic aorta II (8), which ends at the celiac trunk; infrarenal aorta: abdominal aorta IV (103), below "
              "the renal arteries (the sites of Cheng et al. 2003's PC-MRI). Hepatic venous pressure gradient: hepatic "
              "portal vein II (63) minus hepatic vein III (77), which joins the inferior vena cava.",
    "brachial": {"vessel": "15", "site": "outlet"},
    "radial": {"vessel": "40", "site": "outlet"},
    "carotid": {"vessel": "6", "site": "midpoint"},
    "femoral": {"vessel": "49", "site": "inlet"},
    "supraceliac_aorta": {"vessel": "8", "site": "midpoint"},
    "infrarenal_aorta": {"vessel": "103", "site": "midpoint"},
    "portal_vein": {"vessel": "63", "site": "midpoint"},
    "hepatic_vein": {"vessel": "77", "site": "midpoint"},
}

# results.h5 and J sample every 0.5 ms (every coupling step); the CSVs every 1 ms (1 kHz, the
# sampling of a catheter-tip pressure recording), so that the folder stays small (issue 20: the
# CSVs at every 0.5 ms of 321 probes were 56 of its 74 MB, every value also in results.h5).
RUN = {"period_s": None, "cycles": 40, "tolerance": 0.05, "output_interval_s": 0.0005, "csv_interval_s": 0.001}
# Local time stepping: each vessel its own stable step, coupled every coupling_dt_s. Twice fewer
# node updates than the global step (the network's smallest, set by one vessel); the periodic
# state is that of the global step within 0.1 % in every vessel's mean P and Q (measured, and
# tested: tests/coupling/WholeBodyTest.cpp, OptimisedCodeReachesThePreOptimisationPeriodicState).
NUMERICS = {"dx": 0.1, "cfl": 0.9, "coupling_dt_s": 0.0005, "riemann_invariant": "exact", "time_stepping": "local"}
BLOOD = {"density_kg_m3": 1050, "viscosity_Pa_s": 0.0045}
ZETA = 2


class DataError(Exception):
    pass


def fail(msg):
    raise DataError(msg)


def read_csv(path):
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def sha256(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        h.update(f.read())
    return h.hexdigest()


def num(row, key, where):
    try:
        return float(row[key])
    except (KeyError, TypeError, ValueError):
        fail(f"{where}: column '{key}' is missing or not a number ({row.get(key)!r})")


# ---------------------------------------------------------------------------------------------
# Data README sections (carried into metadata, verbatim apart from line joining)
# ---------------------------------------------------------------------------------------------
def readme_sections(text):
    sections, name, lines = {}, None, []
    for line in text.splitlines():
        if line.startswith("## "):
            if name:
                sections[name] = lines
            name, lines = line[3:].strip(), []
        elif name:
            lines.append(line)
    if name:
        sections[name] = lines
    return sections


def bullets(lines):
    """'- ' items of a markdown list, continuation lines joined; a blank line ends the list."""
    out, open_ = [], False
    for line in lines:
        s = line.strip()
        if s.startswith("- "):
            out.append(s[2:])
            open_ = True
        elif s and open_:
            out[-1] += " " + s
        elif not s and out:
            open_ = False
    return out


def paragraph(lines):
    return " ".join(s.strip() for s in lines if s.strip())


def file_table(text):
    rows = {}
    for line in text.splitlines():
        if line.startswith("| `"):
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            for f in cells[0].replace("`", "").split(","):
                rows[f.strip()] = cells[1]
    return rows


# ---------------------------------------------------------------------------------------------
# Model parts
# ---------------------------------------------------------------------------------------------
def build_vessels(rows):
    vessels = []
    for r in rows:
        where = f"vessels.csv id {r.get('id')}"
        law = r["type"].strip()
        if law not in ("artery", "vein", "portal"):
            fail(f"{where}: unknown type '{law}'")
        vessels.append({
            "id": r["id"].strip(), "name": r["name"].strip(), "law": law,
            "length": num(r, "length_cm", where),
            "radius_in": num(r, "radius_in_cm", where), "radius_out": num(r, "radius_out_cm", where),
            "wave_speed": num(r, "wave_speed_cm_s", where), "P0": num(r, "P0_mmHg", where),
            "zeta": ZETA, "_source": r["source"], "_notes": r["notes"],
        })
    return vessels


def build_junctions(topo):
    out = []
    for r in topo:
        if r["kind"].startswith("1D-1D"):
            out.append({"id": r["id"], "outlets": [s.strip() for s in r["parents_outlet_ids"].split(";") if s.strip()],
                        "inlets": [s.strip() for s in r["children_inlet_ids"].split(";") if s.strip()],
                        "_kind": r["kind"], "_notes": r["notes"]})
    return out


def build_beds(micro, topo):
    links = {r["id"]: r for r in topo if r["kind"].startswith("0D")}
    beds = []
    for r in micro:
        mid = r["model_id"]
        where = f"microvasculature.csv {mid}"
        t = links.get(mid)
        if t is None:
            fail(f"{where}: no 0D row in topology.csv")
        if (t["upstream_artery"], t["downstream_vein"]) != (r["upstream_id"], r["downstream_vein_id"]):
            fail(f"{where}: upstream/downstream {r['upstream_id']}/{r['downstream_vein_id']} disagree with "
                 f"topology.csv {t['upstream_artery']}/{t['downstream_vein']}")
        def dec(key):
            num(r, key, where)          # checks it is a number
            return Decimal(r[key].strip())
        Q = dec("Q_mean_ml_s") * _ML                   # m^3/s
        P_in = dec("P_in_mmHg") * _MMHG                # Pa
        R_in = dec("R_in_Pa_s_m3")
        R = {c: dec(f"R_{c}_Pa_s_m3") for c in ("al", "cp", "vn")}
        # data README "Conventions": P_al = P_in - Q R_in, P_cp = P_al - Q R_al, P_vn = P_cp - Q R_cp
        P_al = P_in - Q * R_in
        P_cp = P_al - Q * R["al"]
        P_vn = P_cp - Q * R["cp"]
        P = {"al": P_al, "cp": P_cp, "vn": P_vn}
        bed = {"id": mid, "name": r["name"], "artery": r["upstream_id"], "vein": r["downstream_vein_id"],
               "R_in": R_si(R_in)}
        for c, key in (("al", "arterioles"), ("cp", "capillaries"), ("vn", "venules")):
            bed[key] = {"R": R_si(R[c]), "L": R_si(dec(f"L_{c}_Pa_s2_m3")),
                        "C": C_si(dec(f"C_{c}_m3_Pa")), "P_init": float(P[c] / _MMHG)}
        bed["_target_flow_ml_s"] = num(r, "Q_mean_ml_s", where)
        bed["_P_in_mmHg"] = num(r, "P_in_mmHg", where)
        bed["_P_out_mmHg"] = num(r, "P_out_mmHg", where)
        bed["_P_out_check_mmHg"] = float((P_vn - Q * R["vn"]) / _MMHG)
        bed["_source"] = r["source"]
        note = "; ".join(x for x in (t["region_or_organ"], t["notes"]) if x)
        if note:
            bed["_notes"] = note
        beds.append(bed)
    return beds


def si_value(obj, where, unit):
    if not isinstance(obj, dict) or "value" not in obj:
        fail(f"heart.json {where}: expected {{'value': ..., 'unit': ...}}")
    if obj.get("unit") != unit:
        fail(f"heart.json {where}: unit {obj.get('unit')!r}, expected {unit!r}")
    return float(obj["value"])


def build_heart(H, topo, r_pcp_evidence):
    aorta = [r["children_inlet_ids"] for r in topo if r["kind"] == "heart coupling" and r["children_inlet_ids"]]
    cavae = sorted((r["parents_outlet_ids"] for r in topo if r["kind"] == "heart coupling" and r["parents_outlet_ids"]),
                   key=int)
    if len(aorta) != 1 or len(cavae) != 2:
        fail(f"topology.csv heart coupling rows: aorta {aorta}, venae cavae {cavae} (expected 1 and 2)")
    T = H["timing"]
    activation = {k: float(T[k]) for k in ("t_ac_s", "tau_acp_s", "t_ar_s", "tau_arp_s", "tau_vcp_s", "tau_vrp_s")}
    chambers = {}
    for c in ("ra", "rv", "la", "lv"):
        h = H["chambers"][c]
        chambers[c] = {"E_A": R_si(si_value(h["E_A"], f"chambers.{c}.E_A", "Pa/m^3")),
                       "E_B": R_si(si_value(h["E_B"], f"chambers.{c}.E_B", "Pa/m^3")),
                       "V0": V_si(float(h["V0_m3"])),
                       "S_v": R_si(si_value(h["S_v"], f"chambers.{c}.S_v", "Pa s/m^3")),
                       "V_init": V_si(float(h["V_init_m3_estimated"])),
                       "_notes": f"activation {h['activation']}; V0 = paper's V_cm,0 = 0 (source q_{c}_0 = "
                                 f"{V_si(h['V0_source_value_m3']):g} ml); S_v {h['S_v'].get('source', '')}; "
                                 f"V_init estimated"}
    valves = {}
    for key, v in H["valves"].items():
        if key.startswith("_"):
            continue
        name = key.split(" ")[0]
        valves[name] = {"R": R_si(si_value(v["R"], f"valves.{key}.R", "Pa s/m^3")),
                        "B": B_si(si_value(v["B"], f"valves.{key}.B", "Pa s^2/m^6")),
                        "L": R_si(si_value(v["L"], f"valves.{key}.L", "Pa s^2/m^3")), "_notes": key}
    for name in ("tricuspid", "pulmonary", "mitral", "aortic"):
        if name not in valves:
            fail(f"heart.json: valve '{name}' missing")
    valves = {n: valves[n] for n in ("tricuspid", "pulmonary", "mitral", "aortic")}

    pul = H["pulmonary"]
    comps = []
    for c in ("pas", "pat", "par", "pcp", "pvn"):      # pas first: the pulmonary valve feeds it
        comps.append({"id": c, "C": C_si(si_value(pul[f"C_{c}"], f"pulmonary.C_{c}", "m^3/Pa")),
                      "P_init": float(pul["P_init_mmHg"][c])})
    # Links exactly as heart.json pulmonary._topology.
    link_spec = [("pas", "pat", "pas"), ("pat", "par", "pat"), ("par", "pcp", "par"),
                 ("pcp", "pvn", "pcp"), ("par", "pvn", "psh"), ("pvn", "la", "pvn")]
    links = []
    for frm, to, k in link_spec:
        link = {"from": frm, "to": to, "R": R_si(si_value(pul[f"R_{k}"], f"pulmonary.R_{k}", "Pa s/m^3"))}
        notes = [f"R_{k}" + (f", L_{k}" if f"L_{k}" in pul else "") + " of heart.json pulmonary"]
        if f"L_{k}" in pul:
            L = si_value(pul[f"L_{k}"], f"pulmonary.L_{k}", "Pa s^2/m^3")
            if L <= NO_INERTANCE_SENTINEL_SI:
                notes.append(f"L_{k} = {L:g} Pa s^2/m^3 is the source's 'no inertance' sentinel: resistive link")
            else:
                link["L"] = R_si(L)
        if k == "psh":
            notes.append("shunt")
        if k == "pcp":
            src = si_value(pul["R_pcp_source_value"], "pulmonary.R_pcp_source_value", "Pa s/m^3")
            notes.append(f"R_pcp = {pul['R_pcp']['value']:g} Pa s/m^3 as in heart.json (CellML source value "
                         f"{src:g}, already overridden in the data); data README: {r_pcp_evidence}")
        link["_notes"] = "; ".join(notes)
        links.append(link)
    for k in [k for k in pul if k.startswith(("R_", "L_", "C_")) and not k.endswith("_source_value")]:
        used = {f"C_{c['id']}" for c in comps} | {f"R_{s[2]}" for s in link_spec} | {f"L_{s[2]}" for s in link_spec}
        if k not in used:
            fail(f"heart.json pulmonary.{k} is not mapped to the model")

    return {"aorta": aorta[0], "venae_cavae": cavae, "activation": activation, "chambers": chambers,
            "valves": valves,
            "pulmonary": {"compartments": comps, "links": links, "_topology": pul["_topology"],
                          "_notes": pul["_notes"]},
            "_source": H["_sources"], "_notes": {"chambers": H["chambers"].get("_notes", ""),
                                                 "valves": H["valves"].get("_notes", ""),
                                                 "timing": H["timing"].get("_notes", ""),
                                                 "coupling": H.get("coupling", {})}}


# probes.csv's sites: where a clinician or a modelling paper reads a waveform (the clinical
# sites above, the aorta along its length, the head and the limbs' arteries, the viscera, the
# portal system, the central and limb veins), named "<vessel>_<in|mid|out>" as before. Every
# vessel's inlet, midpoint and outlet stays in results.h5 (vessels/P|Q|A; Python:
# Result.vessel(id)), and a model or a scenario may declare more probes.
PROBE_SITES = [
    ("1", "in"), ("1", "out"), ("2", "mid"), ("4", "mid"), ("8", "mid"), ("35", "mid"), ("101", "mid"),
    ("103", "mid"), ("37", "out"),                                               # aorta, root to bifurcation
    ("6", "mid"), ("5", "mid"), ("12", "mid"), ("24", "mid"), ("22", "mid"),     # carotids, cerebral
    ("15", "out"), ("40", "mid"), ("40", "out"),                                 # brachial, radial (wrist)
    ("49", "in"), ("49", "mid"), ("50", "out"), ("51", "out"),                   # femoral (groin), ankle
    ("34", "mid"), ("36", "mid"), ("56", "mid"), ("58", "mid"), ("102", "mid"),  # celiac, mesenteric, splenic, hepatic, renal
    ("59", "mid"), ("60", "mid"), ("63", "mid"),                                 # portal veins
    ("77", "mid"), ("90", "mid"), ("98", "mid"), ("99", "mid"), ("107", "mid"),  # hepatic vein, jugular, venae cavae
    ("70", "mid"), ("78", "mid"), ("86", "mid"),                                 # femoral, radial, subclavian veins
]


def build_probes(vessels):
    ids = {v["id"] for v in vessels}
    missing = [v for v, _ in PROBE_SITES if v not in ids]
    if missing:
        fail(f"probes: no vessel {missing}")
    x = {"in": 0.0, "mid": 0.5, "out": 1.0}
    return [{"name": f"{v}_{tag}", "vessel": v, "x_rel": x[tag]} for v, tag in PROBE_SITES]


# ---------------------------------------------------------------------------------------------
# Layout: a schematic frontal body map, 100 x 200 units, y down, head at the top, the patient's
# right on the viewer's left (x < 50). Built from rules, not per-vessel drawings:
#  * every vessel end is a node: a junction, the heart, an artery end feeding a bed ("A<id>")
#    or a vein end receiving beds ("V<id>"); a vessel's polyline is its inlet node, optional
#    bend points, its outlet node, so connected vessels meet exactly;
#  * right-side nodes/bends are given once, the left side is their mirror image (x -> 100 - x);
#  * limb veins are their companion artery's nodes and bends shifted a few units (medially in
#    the arms, medially in the legs), run the other way (a vein's inlet is distal);
#  * trunk: aorta on the midline, venae cavae on the patient's right, portal system in front of
#    them in the abdomen, circle of Willis as a ring in the head, beds halfway between their
#    artery's outlet and their vein's inlet.
# ---------------------------------------------------------------------------------------------
CANVAS = [100, 200]
HEART = (52.0, 62.0)

MID_NODES = {
    # aorta and its trunk branches
    "J1": (50.5, 53.0), "J2": (54.0, 50.5), "J4": (57.5, 52.5), "J3": (46.0, 48.5),
    "J13": (51.0, 72.0), "J14": (53.5, 70.5), "J15": (51.0, 76.0), "J16": (51.0, 79.0),
    "J17": (51.0, 81.0), "J18": (51.0, 96.0),
    # vertebro-basilar
    "J25": (50.0, 32.5), "J26": (50.0, 28.5),
    # abdominal organs (portal system and liver)
    "A56": (66.0, 72.0), "V60": (65.5, 74.5),          # spleen
    "A57": (57.5, 66.5), "V62": (59.5, 67.5),          # stomach
    "A36": (57.5, 91.0), "V59": (55.5, 92.0),          # intestine
    "A58": (40.5, 69.5), "V64": (41.0, 66.0),          # liver, hepatic-artery side
    "A63": (41.0, 76.0), "V65": (40.0, 73.0),          # liver, portal side
    "J33": (53.5, 78.5), "J34": (45.5, 77.0),          # portal confluences
    "J35": (44.5, 67.0),                               # hepatic veins
    # venae cavae (patient's right of the aorta)
    "J40": (48.0, 97.5), "J41": (48.0, 84.0), "J42": (48.0, 82.0), "J43": (48.0, 68.0),
    "J53": (47.0, 53.5),
    # cerebral veins (asymmetric in the data: 88 + 89 drain right, 91 left)
    "V88": (36.5, 8.5), "V91": (63.5, 8.5), "V89": (50.0, 39.5), "J50": (39.0, 37.0),
}

RIGHT_NODES = {            # left-side twins are mirrored; names of the twins in MIRROR below
    "J7": (41.0, 48.0), "J6": (44.0, 38.0),
    "J24": (44.5, 23.5), "J30": (44.5, 20.0), "J32": (47.5, 16.5), "J28": (46.0, 27.0),
    "A13": (37.0, 30.5), "A24": (33.0, 19.0), "A30": (45.0, 6.0), "A33": (46.5, 32.5),
    "J9": (24.0, 82.0), "J10": (24.5, 88.5), "A40": (15.0, 106.0), "A42": (20.5, 97.0), "A43": (24.0, 107.0),
    "J19": (41.0, 116.0), "J20": (41.5, 160.0), "A48": (37.0, 130.0), "A50": (43.5, 193.0), "A51": (39.0, 195.0),
    "A102": (37.0, 82.5), "V104": (37.0, 85.0),
    "J48": (38.5, 50.0), "J51": (42.5, 50.5), "V92": (33.5, 29.5),
}
MIRROR = {"J7": "J8", "J6": "J5", "J24": "J23", "J30": "J29", "J32": "J31", "J28": "J27",
          "A13": "A10", "A24": "A23", "A30": "A29", "A33": "A32",
          "J9": "J11", "J10": "J12", "A40": "A45", "A42": "A47", "A43": "A46",
          "J19": "J21", "J20": "J22", "A48": "A53", "A50": "A55", "A51": "A54",
          "A102": "A100", "V104": "V106", "J48": "J49", "J51": "J52", "V92": "V93"}

# Companion-vein nodes: vein node = artery node + offset of the region (right side; mirrored).
VEIN_OFFSET = {"arm": (1.4, 0.6), "leg": (1.6, 0.0)}
VEIN_NODES = {"J45": ("J9", "arm"), "J44": ("J10", "arm"), "V78": ("A40", "arm"), "V79": ("A42", "arm"),
              "V80": ("A43", "arm"),
              "J38": ("J19", "leg"), "J36": ("J20", "leg"), "V72": ("A48", "leg"), "V66": ("A50", "leg"),
              "V67": ("A51", "leg")}
VEIN_MIRROR = {"J45": "J47", "J44": "J46", "V78": "V84", "V79": "V83", "V80": "V82",
               "J38": "J39", "J36": "J37", "V72": "V73", "V66": "V69", "V67": "V68"}

# Bend points, inlet to outlet (right side and midline; right-side vessels are mirrored to their twin).
BENDS = {
    "1": [(52.5, 57.0)], "2": [(52.0, 50.8)], "4": [(56.5, 50.8)], "8": [(58.0, 58.0), (55.0, 66.0)],
    "14": [(44.0, 42.0), (46.0, 36.0)], "15": [(34.0, 48.5), (29.0, 54.0)],
    "12": [(43.5, 32.0), (43.5, 27.0)], "30": [(46.5, 11.0)],
    "40": [(18.0, 86.0)], "42": [(21.5, 91.0)], "43": [(25.0, 92.0)],
    "48": [(38.0, 119.0)], "49": [(41.0, 140.0)], "50": [(43.0, 164.0)], "51": [(39.5, 164.0)],
    "56": [(60.0, 70.0)], "58": [(47.0, 71.0)], "36": [(55.5, 79.0)],
    "59": [(55.0, 84.0)], "60": [(58.0, 78.0)], "62": [(55.0, 73.5)], "65": [(38.5, 70.0)], "99": [(48.5, 65.0)],
    "106": [(55.0, 83.5)], "98": [(47.5, 59.0)], "97": [(53.0, 52.0)],
    "88": [(31.0, 13.0), (30.0, 25.0), (33.0, 32.0)], "89": [(47.0, 37.0)], "90": [(41.0, 44.0)],
    "91": [(69.0, 13.0), (70.0, 25.0), (66.0, 33.0), (61.0, 37.0), (59.0, 44.0)],
    "92": [(34.5, 40.0), (36.0, 46.0)],
}
VESSEL_MIRROR = {"6": "5", "7": "9", "12": "11", "13": "10", "14": "17", "15": "16", "20": "19", "21": "18",
                 "24": "23", "26": "25", "28": "27", "30": "29", "33": "32", "38": "39", "40": "45", "41": "44",
                 "42": "47", "43": "46", "48": "53", "49": "52", "50": "55", "51": "54", "102": "100",
                 "66": "69", "67": "68", "70": "71", "72": "73", "74": "75", "78": "84", "79": "83", "80": "82",
                 "81": "85", "86": "87", "92": "93", "94": "95"}
# Limb veins take their companion artery's bends (shifted, reversed). Right side; mirrored.
COMPANION = {"66": ("50", "leg"), "67": ("51", "leg"), "70": ("49", "leg"), "72": ("48", "leg"),
             "74": ("38", "leg"), "78": ("40", "arm"), "79": ("42", "arm"), "80": ("43", "arm"),
             "81": ("41", "arm"), "86": ("15", "arm")}


def mirror(p):
    return (CANVAS[0] - p[0], p[1])


def shift(p, d):
    return (p[0] + d[0], p[1] + d[1])


def layout_nodes():
    nodes = {"H": HEART}
    nodes.update(MID_NODES)
    for n, p in RIGHT_NODES.items():
        nodes[n] = p
        nodes[MIRROR[n]] = mirror(p)
    for n, (a, region) in VEIN_NODES.items():
        nodes[n] = shift(RIGHT_NODES[a], VEIN_OFFSET[region])
        nodes[VEIN_MIRROR[n]] = mirror(nodes[n])
    return nodes


def vessel_bends():
    bends = dict(BENDS)
    for v, (a, region) in COMPANION.items():
        bends[v] = [shift(p, VEIN_OFFSET[region]) for p in reversed(BENDS.get(a, []))]
    for r, l in VESSEL_MIRROR.items():
        if r in bends:
            bends[l] = [mirror(p) for p in bends[r]]
    return bends


def end_nodes(vessels, junctions, beds, heart):
    """(vessel id, 'in'|'out') -> node name, from the topology."""
    ends = {}
    for j in junctions:
        for v in j["outlets"]:
            ends[(v, "out")] = j["id"]
        for v in j["inlets"]:
            ends[(v, "in")] = j["id"]
    for b in beds:
        ends[(b["artery"], "out")] = f"A{b['artery']}"
        ends[(b["vein"], "in")] = f"V{b['vein']}"
    ends[(heart["aorta"], "in")] = "H"
    for v in heart["venae_cavae"]:
        ends[(v, "out")] = "H"
    return ends


def rnd(p):
    return [round(p[0], 2), round(p[1], 2)]


def build_layout(vessels, junctions, beds, heart):
    nodes = layout_nodes()
    bends = vessel_bends()
    ends = end_nodes(vessels, junctions, beds, heart)
    out_v = {}
    for v in vessels:
        i = v["id"]
        a, b = ends.get((i, "in")), ends.get((i, "out"))
        for n in (a, b):
            if n not in nodes:
                fail(f"layout: vessel {i} end node {n!r} has no position")
        out_v[i] = [rnd(p) for p in [nodes[a]] + bends.get(i, []) + [nodes[b]]]
    out_b = {}
    for bed in beds:
        pa, pv = nodes[f"A{bed['artery']}"], nodes[f"V{bed['vein']}"]
        out_b[bed["id"]] = rnd(((pa[0] + pv[0]) / 2, (pa[1] + pv[1]) / 2))
    unused = set(nodes) - set(ends.values())
    if unused:
        fail(f"layout: nodes {sorted(unused)} are placed but no vessel end uses them")
    return {"_notes": "schematic frontal body map, arbitrary units, _canvas = [width, height], y down; "
                      "patient's right on the viewer's left; polylines run inlet -> outlet",
            "_canvas": CANVAS, "vessels": out_v, "beds": out_b, "heart": rnd(HEART)}


# ---------------------------------------------------------------------------------------------
# Overrides
# ---------------------------------------------------------------------------------------------
def apply_overrides(model, overrides):
    applied = []
    for path, o in overrides.items():
        if not o.get("evidence"):
            fail(f"override {path}: no evidence given")
        if not o.get("source"):
            fail(f"override {path}: no source given")
        parts = path.split("/")
        node = model
        for k in parts[:-1]:
            if isinstance(node, list):
                hits = [x for x in node if x.get("id") == k or f"{x.get('from')}->{x.get('to')}" == k]
                if len(hits) != 1:
                    fail(f"override {path}: '{k}' not found")
                node = hits[0]
            else:
                if k not in node:
                    fail(f"override {path}: '{k}' not found")
                node = node[k]
        last = parts[-1]
        if last not in node:
            fail(f"override {path}: '{last}' not found")
        value = o["value"](model, node, node[last]) if callable(o["value"]) else o["value"]
        if not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
            fail(f"override {path}: value {value!r} is not a positive number")
        applied.append({"path": path, "data_value": node[last], "value": value, "evidence": o["evidence"],
                        "source": o["source"]})
        node[last] = value
        node["_override_" + last] = o["evidence"] + " Source: " + o["source"]
    return applied


# ---------------------------------------------------------------------------------------------
# Validation
# ---------------------------------------------------------------------------------------------
SHARED_VEIN_INLETS = {"88", "89", "91"}


def validate_network(model):
    vessels, junctions, beds, heart = model["vessels"], model["junctions"], model["beds"], model["heart"]
    ids = [v["id"] for v in vessels]
    if len(vessels) != 107 or len(set(ids)) != 107:
        fail(f"expected 107 distinct vessels, got {len(vessels)} ({len(set(ids))} distinct)")
    if len(junctions) != 53:
        fail(f"expected 53 junctions, got {len(junctions)}")
    if len(beds) != 27 or len({b['id'] for b in beds}) != 27:
        fail(f"expected 27 distinct beds, got {len(beds)}")
    law = {v["id"]: v["law"] for v in vessels}
    for v in vessels:
        for k in ("length", "radius_in", "radius_out", "wave_speed"):
            if not v[k] > 0:
                fail(f"vessel {v['id']}: {k} = {v[k]} must be > 0")
        if v["length"] < model["numerics"]["dx"] * 10 - 1e-12:
            fail(f"vessel {v['id']}: length {v['length']} cm holds fewer than 10 cells of dx")
    users = {}

    def attach(v, end, who):
        if v not in law:
            fail(f"{who}: unknown vessel '{v}'")
        users.setdefault((v, end), []).append(who)

    for j in junctions:
        n = len(j["outlets"]) + len(j["inlets"])
        if not 2 <= n <= 4 or not j["outlets"] or not j["inlets"]:
            fail(f"junction {j['id']}: {n} ends ({j['outlets']} -> {j['inlets']})")
        for v in j["outlets"]:
            attach(v, "outlet", f"junction {j['id']}")
        for v in j["inlets"]:
            attach(v, "inlet", f"junction {j['id']}")
    for b in beds:
        attach(b["artery"], "outlet", f"bed {b['id']}")
        attach(b["vein"], "inlet", f"bed {b['id']}")
        if law[b["vein"]] not in ("vein", "portal"):
            fail(f"bed {b['id']}: drains into {b['vein']}, a {law[b['vein']]}")
        if law[b["artery"]] != "artery" and not (b["id"] == "LV II" and law[b["artery"]] == "portal"):
            fail(f"bed {b['id']}: fed by {b['artery']}, a {law[b['artery']]}")
        for c in ("arterioles", "capillaries", "venules"):
            if not (b[c]["R"] > 0 and b[c]["C"] > 0 and b[c]["L"] >= 0):
                fail(f"bed {b['id']} {c}: R, C must be > 0 and L >= 0 ({b[c]})")
        if not b["arterioles"]["P_init"] > b["capillaries"]["P_init"] > b["venules"]["P_init"] > 0:
            fail(f"bed {b['id']}: initial pressures not decreasing")
        # the CSV rounds P to 0.01 mmHg, Q to 1e-3 ml/s and R to 5 digits: allow 0.05 mmHg
        if abs(b["_P_out_check_mmHg"] - b["_P_out_mmHg"]) > 0.05:
            fail(f"bed {b['id']}: P_vn - Q R_vn = {b['_P_out_check_mmHg']:.3f} mmHg, data P_out "
                 f"{b['_P_out_mmHg']} (R_in + R_al + R_cp + R_vn inconsistent with the pressure drop)")
    attach(heart["aorta"], "inlet", "heart (aortic valve)")
    for v in heart["venae_cavae"]:
        attach(v, "outlet", "heart (right atrium)")
    for v in ids:
        for end in ("inlet", "outlet"):
            who = users.get((v, end), [])
            want = 2 if (end == "inlet" and v in SHARED_VEIN_INLETS) else 1
            if len(who) != want:
                fail(f"vessel {v}: its {end} is attached {len(who)} times ({who}), expected {want}")
    if law[heart["aorta"]] != "artery" or any(law[v] != "vein" for v in heart["venae_cavae"]):
        fail("heart: aorta must be an artery and the venae cavae veins")
    comps = [c["id"] for c in heart["pulmonary"]["compartments"]]
    for lk in heart["pulmonary"]["links"]:
        if lk["from"] not in comps or (lk["to"] not in comps and lk["to"] != "la"):
            fail(f"pulmonary link {lk['from']}->{lk['to']}: unknown compartment")
    if sum(1 for lk in heart["pulmonary"]["links"] if lk["to"] == "la") != 1:
        fail("pulmonary: exactly one link must empty into 'la'")
    if len({p["name"] for p in model["probes"]}) != len(model["probes"]):
        fail("probes: names must be unique")
    k = model["run"]["output_interval_s"] / model["numerics"]["coupling_dt_s"]
    if abs(k - round(k)) > 1e-9 or round(k) < 1:
        fail("run.output_interval_s must be a whole multiple of numerics.coupling_dt_s")


def validate_layout(model):
    """Every vessel and bed drawn; ends that meet in the network meet in the drawing."""
    vessels, junctions, beds, heart = model["vessels"], model["junctions"], model["beds"], model["heart"]
    ids = [v["id"] for v in vessels]
    lay = model["layout"]
    if set(lay["vessels"]) != set(ids) or set(lay["beds"]) != {b["id"] for b in beds}:
        fail("layout: vessels/beds missing")
    for j in junctions:
        pts = {tuple(lay["vessels"][v][-1]) for v in j["outlets"]} | {tuple(lay["vessels"][v][0]) for v in j["inlets"]}
        if len(pts) != 1:
            fail(f"layout: ends at junction {j['id']} do not coincide: {sorted(pts)}")
    hp = tuple(lay["heart"])
    if tuple(lay["vessels"][heart["aorta"]][0]) != hp or any(tuple(lay["vessels"][v][-1]) != hp
                                                             for v in heart["venae_cavae"]):
        fail("layout: heart couplings do not meet at the heart")
    for b in beds:
        pa, pv = lay["vessels"][b["artery"]][-1], lay["vessels"][b["vein"]][0]
        pb = lay["beds"][b["id"]]
        if any(abs(pb[i] - (pa[i] + pv[i]) / 2) > 0.01 for i in (0, 1)):
            fail(f"layout: bed {b['id']} at {pb} is not between its artery's outlet {pa} and vein's inlet {pv}")
    W, Hh = lay["_canvas"]
    for v, pl in lay["vessels"].items():
        if len(pl) < 2 or any(not (0 <= x <= W and 0 <= y <= Hh) for x, y in pl):
            fail(f"layout: vessel {v} polyline {pl} leaves the canvas")
        if pl[0] == pl[-1]:
            fail(f"layout: vessel {v} has zero extent")


# ---------------------------------------------------------------------------------------------
# Output: readable, stable JSON (flat objects and short arrays on one line)
# ---------------------------------------------------------------------------------------------
def _scalar(x):
    return not isinstance(x, (dict, list))


def _inline(x, one):
    """One line for short values, for records of scalars (a vessel) and for lists of points."""
    if _scalar(x) or len(one) <= 110:
        return True
    vals = list(x.values()) if isinstance(x, dict) else x
    if all(_scalar(v) for v in vals):
        return isinstance(x, dict) or len(one) <= 400
    return isinstance(x, list) and len(one) <= 400 and all(
        _scalar(v) or (isinstance(v, list) and all(_scalar(e) for e in v)) for v in vals)


def dumps(x, ind=0):
    one = json.dumps(x, ensure_ascii=False)
    if _inline(x, one):
        return one
    pad, pad1 = " " * ind, " " * (ind + 1)
    if isinstance(x, dict):
        items = [f"{pad1}{json.dumps(k, ensure_ascii=False)}: {dumps(v, ind + 1)}" for k, v in x.items()]
        return "{\n" + ",\n".join(items) + "\n" + pad + "}"
    items = [pad1 + dumps(v, ind + 1) for v in x]
    return "[\n" + ",\n".join(items) + "\n" + pad + "]"


# ---------------------------------------------------------------------------------------------
def build(data_dir):
    paths = {f: os.path.join(data_dir, f) for f in DATA_FILES}
    for f, p in paths.items():
        if not os.path.isfile(p):
            fail(f"data file {p} not found (use --data DIR)")
    vrows = read_csv(paths["vessels.csv"])
    topo = read_csv(paths["topology.csv"])
    micro = read_csv(paths["microvasculature.csv"])
    with open(paths["heart.json"], encoding="utf-8") as f:
        H = json.load(f)
    with open(paths["README.md"], encoding="utf-8") as f:
        readme = f.read()

    vessels = build_vessels(vrows)
    junctions = build_junctions(topo)
    beds = build_beds(micro, topo)
    sec = readme_sections(readme)
    ev = [b for b in bullets(sec.get("Sources", [])) if b.startswith("Pulmonary capillary resistance")]
    if len(ev) != 1:
        fail("data README: the 'Pulmonary capillary resistance R_pcp' paragraph (evidence for R_pcp) not found")
    heart = build_heart(H, topo, ev[0])
    run = dict(RUN, period_s=float(H["cardiac_period_s"]))

    table = file_table(readme)
    n_src = {}
    for r in vrows:
        key = "estimated" if r["source"].startswith("estimated") else r["source"].split(" ")[0]
        n_src[key] = n_src.get(key, 0) + 1
    provenance = {
        "vessels.csv": f"geometry copied ({', '.join(f'{k}: {n}' for k, n in n_src.items() if k != 'estimated')} "
                       f"rows, with the adjustments in each row's notes), arterial and venous wave speeds computed "
                       f"(Mynard & Smolich 2015 law; Mueller-Toro law), P0 computed (steady solve); "
                       f"{n_src.get('estimated', 0)} veins and portal veins estimated",
        "topology.csv": "connections of paper Tables 1-3 (bed links copied from Tables 2-3); order of venous "
                        "confluences is anatomical inference",
        "microvasculature.csv": "all 27 beds estimated (resistances computed from a steady solve at target flows)",
        "heart.json": "E_A, E_B, valves, timing, pulmonary R/C/L copied from CellML (ADAN-86); V0 = 0 (paper); "
                      "S_v and initial volumes estimated; R_pcp lowered (evidence in its notes); pulmonary "
                      "P_init computed (lumped surrogate)",
        "README.md": "description of the data set and its sources",
    }
    metadata = {
        "generated_by": SCRIPT,
        "sources": {
            "data_dir": os.path.relpath(os.path.abspath(data_dir), REPO),
            "files": {f: {"sha256": sha256(paths[f]), "content": table.get(f, "the data set's description, sources and conventions"), "provenance": provenance[f]}
                      for f in DATA_FILES},
            "provenance_kinds": bullets(readme.split("## Sources")[0].split("`source` column):", 1)[-1].splitlines()),
            "sources": bullets(sec.get("Sources", [])),
            "conventions": bullets(sec.get("Conventions", [])),
            "known_gaps": paragraph(sec.get("Known gaps", [])),
        },
        "conversions": "1 mmHg = 133.322 Pa, 1 ml = 1e-6 m^3; bed P_init from the data README's Conventions "
                       "(P_al = P_in - Q R_in, P_cp = P_al - Q R_al, P_vn = P_cp - Q R_cp with Q_mean_ml_s, "
                       "P_in_mmHg), computed in SI",
        "interpretations": [
            f"pulmonary L = {NO_INERTANCE_SENTINEL_SI:g} Pa s^2/m^3 (source's 'no inertance' sentinel, heart.json "
            f"pulmonary._notes) -> link without L (resistive)",
        ],
        "overrides": [],
    }
    model = {
        "hemoloop_model": 1,
        "name": "whole_body",
        "description": "Closed-loop whole-body circulation of Liu & Suito: 107 1D vessels (arteries, veins, portal "
                       "veins), 53 junctions, 27 three-compartment microvascular beds, a four-chamber heart with "
                       "pulmonary RLC compartments. Generated from data/whole_body; do not edit by hand, edit the "
                       "data or the script's OVERRIDES and rerun " + SCRIPT + ".",
        "metadata": metadata,
        "units": {"length": "cm", "pressure": "mmHg"},
        "blood": dict(BLOOD),
        "numerics": dict(NUMERICS),
        "run": run,
        "vessels": vessels,
        "junctions": junctions,
        "beds": beds,
        "heart": heart,
        "probes": build_probes(vessels),
        "clinical_sites": CLINICAL_SITES,
    }
    validate_network(model)                 # the data as given
    model["layout"] = build_layout(vessels, junctions, beds, heart)
    validate_layout(model)
    # Overrides last (bed P_init stays the data's steady state), then everything is checked again.
    overrides = dict(OVERRIDES)
    add_pwdb_radii_overrides(overrides, micro)
    add_pelvis_overrides(overrides)
    add_heart_overrides(overrides)
    metadata["overrides"] = apply_overrides(model, overrides)
    validate_network(model)
    flows = steady_flows(model)
    for v in model["vessels"]:
        v["initial_flow"] = flows[v["id"]]
    metadata["unstressed_volumes"] = add_unstressed_volumes(model)
    metadata["initial_state"] = (
        "A = A0 (P = P0, the steady mean pressure), Q = initial_flow: the mean flow of a steady Poiseuille "
        f"solve of this model (aortic root at vessel 1's P0, right atrium at {STEADY_P_RA_MMHG} mmHg); beds at "
        "their P_init, chambers at V_init, lungs at P_init. See steady_flows() in " + SCRIPT + ".")
    return model


# ---------------------------------------------------------------------------------------------
# Unstressed volumes V0 (issue 15): an estimate, not data. The paper's 0D equations carry no
# unstressed volume, so the model holds ~2.2 L where a 70 kg adult has ~5 L. Solute transport needs
# the real volumes (V = V0 + C P); V0 changes no pressure or flow. Target: 5 L distributed as Guyton
# & Hall (Textbook of Medical Physiology, "Overview of the circulation") give it: systemic veins
# 64 %, systemic arteries 13 %, systemic arterioles and capillaries 7 %, heart 7 %, pulmonary
# vessels 9 %. What the 1D vessels, the chambers and the stressed 0D volumes already hold is
# subtracted per class; the rest goes to the bed compartment of that class (arterioles: the
# arteries outside the 1D network; capillaries: the 7 % of arterioles and capillaries; venules:
# the veins outside the 1D network, portal veins counted as veins), shared between the beds in
# proportion to their mean inflow (the same transit time per class in every organ: a stated
# simplification), and to the pulmonary compartments in proportion to their stressed volume. The
# chambers hold their real volumes already (V_init). The liver's share that results is reported.
BLOOD_VOLUME_ML = 5000.0
VOLUME_FRACTIONS = {"systemic_veins": 0.64, "systemic_arteries": 0.13, "arterioles_and_capillaries": 0.07,
                    "pulmonary": 0.09, "heart": 0.07}


def _cone_volume(v):
    r1, r2 = v["radius_in"], v["radius_out"]
    return math.pi * v["length"] * (r1 * r1 + r1 * r2 + r2 * r2) / 3.0


def add_unstressed_volumes(model):
    beds, heart = model["beds"], model["heart"]
    vol = {"artery": 0.0, "vein": 0.0, "portal": 0.0}
    for v in model["vessels"]:
        vol[v["law"]] += _cone_volume(v)
    names = ["arterioles", "capillaries", "venules"]
    stressed = [sum(b[n]["C"] * b[n]["P_init"] for b in beds) for n in names]
    target = {k: f * BLOOD_VOLUME_ML for k, f in VOLUME_FRACTIONS.items()}
    missing = {
        "arterioles": target["systemic_arteries"] - vol["artery"] - stressed[0],
        "capillaries": target["arterioles_and_capillaries"] - stressed[1],
        "venules": target["systemic_veins"] - vol["vein"] - vol["portal"] - stressed[2],
    }
    for k, x in missing.items():
        if x <= 0:
            fail(f"unstressed volumes: the model already holds more than the target in the {k}' class ({x:.1f} ml)")
    vessels = {v["id"]: v for v in model["vessels"]}
    inflow = {b["id"]: vessels[b["artery"]]["initial_flow"] for b in beds}
    total_in = sum(inflow.values())
    for b in beds:
        for n in names:
            b[n]["V0"] = round(missing[n] * inflow[b["id"]] / total_in, 3)
    pul = heart["pulmonary"]["compartments"]
    pul_stressed = [c["C"] * c["P_init"] for c in pul]
    pul_missing = target["pulmonary"] - sum(pul_stressed)
    if pul_missing <= 0:
        fail("unstressed volumes: the lungs already hold more than the target")
    for c, sv in zip(pul, pul_stressed):
        c["V0"] = round(pul_missing * sv / sum(pul_stressed), 3)
    heart_ml = sum(c["V_init"] for c in heart["chambers"].values())
    liver = sum(sum(b[n]["V0"] + b[n]["C"] * b[n]["P_init"] for n in names) for b in beds if b["id"] in ("LV I", "LV II"))
    total = (sum(vol.values()) + sum(stressed) + sum(b[n]["V0"] for b in beds for n in names) + sum(pul_stressed)
             + sum(c["V0"] for c in pul) + heart_ml)
    return {
        "rule": "V0 per bed compartment = (target of its class - what the 1D vessels and the stressed volumes hold) x "
                "(bed inflow / total bed inflow); pulmonary V0 in proportion to stressed volume; " + SCRIPT +
                " add_unstressed_volumes()",
        "target_ml": BLOOD_VOLUME_ML,
        "fractions": VOLUME_FRACTIONS,
        "sources": "Guyton & Hall, Textbook of Medical Physiology, 'Overview of the circulation' (distribution of "
                   "the blood volume)",
        "added_ml": {k: round(x, 1) for k, x in missing.items()} | {"pulmonary": round(pul_missing, 1)},
        "heart_ml": heart_ml,
        "total_ml_at_start": round(total, 1),
        "liver_fraction": round(liver / total, 3),
    }


# ---------------------------------------------------------------------------------------------
# Initial state: steady Poiseuille flows
# ---------------------------------------------------------------------------------------------
# The paper starts from Q = 0 everywhere. With the beds and chambers started at their steady
# pressures (data README, Conventions) that start is far from equilibrium: the right atrium pushes
# ~90 ml/s back up the venae cavae in the first 20 ms and the wave collapses the small cerebral
# veins (88/89) within the first beat. So every vessel starts with the mean flow of a steady
# Poiseuille solve of this very model (vessel resistances 8 mu L / (pi r^4) integrated over the
# taper, bed resistances R_in + R_al + R_cp + R_vn, aortic root at vessel 1's P0, right atrium at
# STEADY_P_RA_MMHG, as data/whole_body/tools/steady_network.py does). The periodic state does not
# depend on the start; only the transient does.
STEADY_P_RA_MMHG = 4.0


def steady_flows(model):
    mu = model["blood"]["viscosity_Pa_s"]
    vessels, junctions, beds, heart = model["vessels"], model["junctions"], model["beds"], model["heart"]
    parent = {}

    def find(x):
        while parent.setdefault(x, x) != x:
            x = parent[x]
        return x

    for j in junctions:
        ends = [(v, "out") for v in j["outlets"]] + [(v, "in") for v in j["inlets"]]
        for e in ends[1:]:
            parent[find(ends[0])] = find(e)
    for b in beds:  # several beds may share a vein inlet: that is one node
        find((b["vein"], "in"))

    def vres(v):  # cm units -> SI
        L, r1, r2 = v["length"] / 100, v["radius_in"] / 100, v["radius_out"] / 100
        integ = L / r1 ** 4 if abs(r2 - r1) < 1e-12 else L / (3 * (r2 - r1)) * (1 / r1 ** 3 - 1 / r2 ** 3)
        return 8 * mu / math.pi * integ

    mmhg_s_ml = 133.322 / 1e-6
    edges = [(find((v["id"], "in")), find((v["id"], "out")), vres(v), v["id"]) for v in vessels]
    for b in beds:
        R = (b.get("R_in", 0) + sum(b[c]["R"] for c in ("arterioles", "capillaries", "venules"))) * mmhg_s_ml
        edges.append((find((b["artery"], "out")), find((b["vein"], "in")), R, None))
    by_id = {v["id"]: v for v in vessels}
    fixed = {find((heart["aorta"], "in")): by_id[heart["aorta"]]["P0"] * 133.322}
    for vc in heart["venae_cavae"]:
        fixed[find((vc, "out"))] = STEADY_P_RA_MMHG * 133.322
    nodes = sorted({e[0] for e in edges} | {e[1] for e in edges}, key=str)
    free = [n for n in nodes if n not in fixed]
    idx = {n: k for k, n in enumerate(free)}
    N = len(free)
    A = [[0.0] * N for _ in range(N)]
    rhs = [0.0] * N
    for (u, w, R, _) in edges:
        g = 1.0 / R
        for (x, y) in ((u, w), (w, u)):
            if x in idx:
                A[idx[x]][idx[x]] += g
                if y in idx:
                    A[idx[x]][idx[y]] -= g
                else:
                    rhs[idx[x]] += g * fixed[y]
    for c in range(N):  # Gaussian elimination, partial pivoting
        p = max(range(c, N), key=lambda r: abs(A[r][c]))
        A[c], A[p], rhs[c], rhs[p] = A[p], A[c], rhs[p], rhs[c]
        for r in range(c + 1, N):
            f = A[r][c] / A[c][c]
            if f:
                row, rc = A[r], A[c]
                for k in range(c, N):
                    row[k] -= f * rc[k]
                rhs[r] -= f * rhs[c]
    x = [0.0] * N
    for r in range(N - 1, -1, -1):
        x[r] = (rhs[r] - sum(A[r][k] * x[k] for k in range(r + 1, N))) / A[r][r]
    P = dict(fixed)
    P.update({n: x[idx[n]] for n in free})
    flows = {}
    for (u, w, R, vid) in edges:
        if vid is not None:
            flows[vid] = (P[u] - P[w]) / R * 1e6  # ml/s
    return flows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default=DEFAULT_DATA, help=f"data directory (default {DEFAULT_DATA})")
    ap.add_argument("--out", default=DEFAULT_OUT, help=f"output model file (default {DEFAULT_OUT})")
    a = ap.parse_args(argv)
    try:
        model = build(a.data)
    except DataError as e:
        print(f"build_whole_body_model: ERROR: {e}", file=sys.stderr)
        return 1
    text = dumps(model) + "\n"
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    tmp = a.out + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(tmp, a.out)
    n_law = {}
    for v in model["vessels"]:
        n_law[v["law"]] = n_law.get(v["law"], 0) + 1
    print(f"{a.out}: {len(model['vessels'])} vessels ({', '.join(f'{n} {k}' for k, n in sorted(n_law.items()))}), "
          f"{len(model['junctions'])} junctions, {len(model['beds'])} beds, heart + "
          f"{len(model['heart']['pulmonary']['compartments'])} pulmonary compartments / "
          f"{len(model['heart']['pulmonary']['links'])} links, {len(model['probes'])} probes, "
          f"{len(model['metadata']['overrides'])} overrides; all 214 vessel ends attached (88/89/91 inlets: 2 beds each)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
