"""Every scenario of models/scenarios run on the built-in body, its response against the
literature value its file cites (direction and size; README "Changing the body", table of
measured values). The body is being made more physiological on another branch, so the bounds
are the literature's ranges, not the values this body happens to give.

Whole-body runs to the CLI's default stop (J < 0.05), 2 threads: about 5-15 s each."""

import os

import pytest

import hemoloop
from conftest import MODELS

SCENARIOS = os.path.join(MODELS, "scenarios")
MMHG = 133.322


def run(*scenarios, **sets):
    m = hemoloop.Model.builtin()
    for s in scenarios:
        m.apply(os.path.join(SCENARIOS, s))
    r = hemoloop.run(m, threads=2, progress=False)
    assert r.summary["status"] == "completed"
    return r.summary


@pytest.fixture(scope="module")
def base():
    return run()


def aortic_pwv(s):
    """Aortic PWV [m/s], aortic root to the femoral midpoint: path length over the foot-to-foot
    transit time (summary.json pulse_wave, vessel 49, R. femoral). The carotid-femoral difference
    of the clinical measure is not used: in the stiffened bodies the carotid foot is found at a
    reflected upstroke (age_50: carotid transit 0.27 s against 0.11 s to the femoral), while on
    the built-in body the two were 5.3 m/s when this was written (root-femoral 5.30, carotid-femoral
    5.31); since issue 14 they are 4.91 and 4.42 m/s at the default grid."""
    fem = s["pulse_wave"]["49"]
    return fem["distance_cm"] / 100 / fem["pwtt_s"]


def within_factor_two(measured_ratio, literature_ratio):
    """The relative change measured is within a factor of two of the literature's relative change
    (same sign, half to twice its size): the rule every size below is judged by."""
    lit, got = literature_ratio - 1, measured_ratio - 1
    return lit * got > 0 and 0.5 <= got / lit <= 2.0


def pulse_pressure(s, vessel="1"):
    v = s["vessels"][vessel]
    return v["P_max_mmHg"] - v["P_min_mmHg"]


def report(name, **values):
    print(f"\n{name}: " + ", ".join(f"{k} = {v:.4g}" for k, v in values.items()))


# --- arterial stiffening with age ----------------------------------------------------------------
# Reference Values for Arterial Stiffness' Collaboration, Eur Heart J 2010;31:2338-2350, normal
# values (optimal/normal blood pressure, n = 1455), carotid-femoral PWV mean (mean - 2 SD ... mean
# + 2 SD) [m/s]: 30-39 y 6.5 (3.8-9.2), 50-59 y 8.3 (4.5-12.1), >= 70 y 10.9 (5.5-16.3).
AGES = {"age_30.json": (6.5, 3.8, 9.2), "age_50.json": (8.3, 4.5, 12.1), "age_70.json": (10.9, 5.5, 16.3)}


def test_stiffening_with_age_raises_pwv_and_pulse_pressure(base):
    got = {a: run(a) for a in AGES}
    pwv = {a: aortic_pwv(s) for a, s in got.items()}
    pp = {a: pulse_pressure(s) for a, s in got.items()}
    report("age", base_pwv=aortic_pwv(base), base_pp=pulse_pressure(base),
           **{f"pwv_{a[4:6]}": pwv[a] for a in AGES}, **{f"pp_{a[4:6]}": pp[a] for a in AGES})
    for a, (mean, lo, hi) in AGES.items():
        assert lo <= pwv[a] <= hi, (a, pwv[a])  # inside the normal range (mean +- 2 SD) of that age
    assert pwv["age_30.json"] < pwv["age_50.json"] < pwv["age_70.json"]
    # Pulse pressure widens with age: Franklin et al., Circulation 1997;96:308-315 (Framingham;
    # its abstract: after age 50 to 60 diastolic pressure falls and pulse pressure rises steeply).
    # The sizes, PP about 45 mmHg at 30-39 y and about 65 mmHg at 70-79 y (x1.44), were read off
    # its figures from memory by the scenario's first author and could not be checked against the
    # paper (2026-12-15): the direction is the source's, the x1.44 is unverified.
    assert pp["age_30.json"] < pp["age_50.json"] < pp["age_70.json"]
    assert within_factor_two(pp["age_70.json"] / pp["age_30.json"], 65 / 45), pp


# --- hypertension --------------------------------------------------------------------------------
def test_hypertension_raises_pressure_not_flow(base):
    s = run("hypertension.json")
    map0, map1 = base["vessels"]["1"]["P_mean_mmHg"], s["vessels"]["1"]["P_mean_mmHg"]
    report("hypertension", map0=map0, map1=map1, co0=base["cardiac_output_l_min"], co1=s["cardiac_output_l_min"])
    # Lund-Johansen 1980: established essential hypertension is a raised total peripheral
    # resistance with a normal or lowered cardiac output, so the mean pressure rises.
    assert map1 > map0 * 1.05
    assert s["cardiac_output_l_min"] <= base["cardiac_output_l_min"] * 1.02


# --- haemorrhage ---------------------------------------------------------------------------------
def test_haemorrhage_lowers_cardiac_output(base):
    v0 = base["blood_volume_ml"]["start"]
    s10, s20 = run("haemorrhage_10.json"), run("haemorrhage_20.json")
    lost10, lost20 = 1 - s10["blood_volume_ml"]["start"] / v0, 1 - s20["blood_volume_ml"]["start"] / v0
    co0, co10, co20 = (x["cardiac_output_l_min"] for x in (base, s10, s20))
    report("haemorrhage", lost10=lost10, lost20=lost20, co0=co0, co10=co10, co20=co20)
    # The scenarios remove 10 % and 20 % of the body's blood volume, from its venous reservoir.
    assert lost10 == pytest.approx(0.10, abs=0.01) and lost20 == pytest.approx(0.20, abs=0.01)
    # Guyton & Hall, Textbook of Medical Physiology (ch. "Circulatory shock", figure "effect of
    # hemorrhage on cardiac output and arterial pressure"): cardiac output falls with the volume
    # lost and reaches zero only at about 40-45 % of the blood volume removed; this body has no
    # reflexes, so the fall starts with the first loss.
    assert co20 < co10 < co0
    assert co20 > 0.5 * co0  # > 0 at 20 %: halfway to the 40 % at which output stops


# --- exercise ------------------------------------------------------------------------------------
# Rowell, Physiol Rev 1974;54:75-159: in moderate upright dynamic exercise (heart rate about 120)
# cardiac output about doubles (x2) and the working limbs' flow rises severalfold.
@pytest.fixture(scope="module")
def exercise():
    return run("exercise.json")


def test_exercise_raises_cardiac_output_and_limb_flow(base, exercise):
    s = exercise
    co0, co1 = base["cardiac_output_l_min"], s["cardiac_output_l_min"]
    legs = ["M17", "M18", "M19", "M20", "M21", "M22"]
    q0 = sum(base["beds"][b]["Q_mean_ml_s"] for b in legs)
    q1 = sum(s["beds"][b]["Q_mean_ml_s"] for b in legs)
    map0, map1 = base["vessels"]["1"]["P_mean_mmHg"], s["vessels"]["1"]["P_mean_mmHg"]
    report("exercise", co0=co0, co1=co1, legs0=q0, legs1=q1, map0=map0, map1=map1, period=s["period_s"])
    assert s["period_s"] == 0.5  # 120 bpm
    assert co1 > co0 and q1 > q0  # the direction Rowell reports
    # Halved resistances pass at most twice the flow at the pressure the legs get.
    assert q1 / q0 <= 2 * map1 / map0 * 1.05


@pytest.mark.xfail(strict=True, reason="the size: this body reaches x1.28 (4.76 -> 6.10 L/min); exercise also raises "
                   "contractility (Palatini et al. 1994, to exhaustion: SBP/ESV x2.3) and venous return (venoconstriction, "
                   "muscle pump), which the scenario leaves fixed: no source sizes them at 120 bpm (exercise.json _notes)")
def test_exercise_cardiac_output_doubles(base, exercise):
    assert within_factor_two(exercise["cardiac_output_l_min"] / base["cardiac_output_l_min"], 2.0)


# --- portal hypertension (cirrhosis) -------------------------------------------------------------
def test_portal_hypertension_raises_portal_pressure_and_lowers_portal_flow(base):
    s = run("portal_hypertension.json")
    hvpg0 = base["vessels"]["63"]["P_mean_mmHg"] - base["vessels"]["65"]["P_mean_mmHg"]
    hvpg1 = s["vessels"]["63"]["P_mean_mmHg"] - s["vessels"]["65"]["P_mean_mmHg"]
    q0, q1 = base["vessels"]["63"]["Q_mean_ml_s"], s["vessels"]["63"]["Q_mean_ml_s"]
    report("portal hypertension", gradient0=hvpg0, gradient1=hvpg1, portal_p0=base["vessels"]["63"]["P_mean_mmHg"],
           portal_p1=s["vessels"]["63"]["P_mean_mmHg"], portal_q0=q0, portal_q1=q1)
    # Baveno VI (de Franchis, J Hepatol 2015;63:743-752): the portal-hepatic gradient (HVPG) is
    # 1-5 mmHg normally; >= 10 mmHg is clinically significant portal hypertension.
    assert hvpg1 >= 10
    assert s["vessels"]["63"]["P_mean_mmHg"] > base["vessels"]["63"]["P_mean_mmHg"]
    assert q1 < q0  # the portal flow to the liver falls (no collaterals in this body)


# --- partial hepatectomy -------------------------------------------------------------------------
def test_hepatectomy_raises_portal_pressure_and_lowers_hepatic_artery_flow(base):
    s = run("hepatectomy_70.json")
    p0, p1 = base["vessels"]["63"]["P_mean_mmHg"], s["vessels"]["63"]["P_mean_mmHg"]
    ha0, ha1 = base["vessels"]["58"]["Q_mean_ml_s"], s["vessels"]["58"]["Q_mean_ml_s"]
    report("hepatectomy", portal_p0=p0, portal_p1=p1, ha_q0=ha0, ha_q1=ha1)
    # Audebert et al. (Comput Methods Appl Mech Eng 2017;314:102-125, the paper's reference, and
    # J Biomech, doi:10.1016/j.jbiomech.2016.11.037; pigs, major resection): portal pressure up,
    # hepatic-artery flow down. Their numbers were not available (scenario file, _notes); the sizes
    # are from pigs with an 80 % resection (Hammond et al., Clin Sci 2019;133:153-166, abstract):
    # portal venous pressure 9.3 -> 13.0 mmHg (x1.40), hepatic arterial flow 70.8 -> 41.8 ml/min
    # (x0.59).
    assert within_factor_two(p1 / p0, 13.0 / 9.3), p1 / p0
    assert within_factor_two(ha1 / ha0, 41.8 / 70.8), ha1 / ha0


# --- carotid stenosis ----------------------------------------------------------------------------
# Archie et al., Surgery 1981;89:67-72: internal carotid flow measured (electromagnetic flowmeter)
# before and after endarterectomy in 47 patients. In the 25 arteries whose flow the stenosis
# reduced (Qpre/Qpost < 0.70), Qpre/Qpost = -10.10 x + 10.06 against the fractional area stenosis
# x: normal flow (1) up to x = 0.90, a 40 % fall at x = 0.94. So at 50 % and 75 % by area
# (29 % and 50 % by diameter) the internal carotid keeps its flow: the fall must stay under the
# 30 % that made a stenosis flow-reducing in that study (the factor-of-two rule cannot apply to a
# literature change of zero). The body has no cerebral autoregulation, which in the patients
# dilates the distal bed; collateral flow through its circle of Willis it has.
CAROTID = ("carotid_stenosis_50.json", "carotid_stenosis_75.json")


@pytest.fixture(scope="module")
def carotid():
    return {f: run(f) for f in CAROTID}


def test_carotid_stenosis_lowers_internal_carotid_flow_the_more_the_narrower(base, carotid):
    q0 = base["vessels"]["11"]["Q_mean_ml_s"]
    q = {f: s["vessels"]["11"]["Q_mean_ml_s"] for f, s in carotid.items()}
    mca0 = base["vessels"]["23"]["Q_mean_ml_s"]
    report("carotid stenosis", ica_q0=q0, ica_q50=q["carotid_stenosis_50.json"], ica_q75=q["carotid_stenosis_75.json"],
           mca_q0=mca0, mca_q50=carotid["carotid_stenosis_50.json"]["vessels"]["23"]["Q_mean_ml_s"],
           mca_q75=carotid["carotid_stenosis_75.json"]["vessels"]["23"]["Q_mean_ml_s"])
    for s in carotid.values():
        assert "11_distal" in s["vessels"]  # the stenosis was added: the loader split vessel 11 there
    # A narrower lumen is a larger resistance (Young & Tsai): less flow, the less the narrower.
    assert q["carotid_stenosis_75.json"] < q["carotid_stenosis_50.json"] < q0


@pytest.mark.parametrize("scenario", [
    "carotid_stenosis_50.json",
    pytest.param("carotid_stenosis_75.json", marks=pytest.mark.xfail(
        strict=True, reason="the size: this body's internal carotid loses a third of its flow at 75 % by area (4.49 -> "
        "2.99 ml/s, x0.66) where the patients' stays normal: its distal bed does not autoregulate (dilate) and its circle of "
        "Willis takes the flow instead (L. MCA keeps 95 %: 2.65 -> 2.52 ml/s); README, scenarios")),
])
def test_carotid_stenosis_below_critical_keeps_internal_carotid_flow(base, carotid, scenario):
    ratio = carotid[scenario]["vessels"]["11"]["Q_mean_ml_s"] / base["vessels"]["11"]["Q_mean_ml_s"]
    assert ratio >= 0.70, ratio  # Archie et al.: not flow-reducing below 90 % by area


def test_model_add_appends_a_stenosis_and_refuses_what_cannot_be_added():
    m = hemoloop.Model.builtin().add(
        "stenoses", {"id": "lica", "vessel": "11", "position": 0.1, "length": "10 mm", "area_reduction": 0.5})
    assert m.get("stenoses/lica/length") == pytest.approx(1.0)  # in the file's cm
    m.set("stenoses/lica/area_reduction", 0.75)
    assert m.get("stenoses/lica/area_reduction") == 0.75
    assert m.overrides[0]["path"] == "stenoses/lica" and m.overrides[0]["old"] is None
    with pytest.raises(hemoloop.ModelError, match="'vessels' cannot be added to"):
        hemoloop.Model.builtin().add("vessels", {"id": "x"})
    bad = hemoloop.Model.builtin().add("stenoses", {"id": "s", "vessel": "999", "length": 1, "area_reduction": 0.5})
    with pytest.raises(hemoloop.ModelError, match=r"unknown vessel id '999'.*\[changed by add stenoses/s\]"):
        bad.validate()
