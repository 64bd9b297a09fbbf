"""hemoloop.run: the CLI's computation and files (bit-identical), the result's accessors, errors
as exceptions with the CLI's message, the GIL released, Ctrl-C."""

import json
import os
import signal
import threading
import time

import h5py
import numpy as np
import pandas as pd
import pytest

import hemoloop
from conftest import BODY, CCA, PULSE, read_json

# A coarse periodic run of the common carotid artery: 2 cycles on a 1 cm grid (seconds).
COARSE = dict(dx=0.01, cycles=2, tol=1e-9)


def without_timings(summary):
    """summary.json without what depends on the clock or the process (wall seconds, folder)."""
    s = json.loads(json.dumps(summary))
    for k in ("wall_seconds", "wall_seconds_per_cycle"):
        s.pop(k, None)
    return s


def test_bit_identical_to_the_cli(cli, scratch):
    m = hemoloop.Model.load(CCA).scale("vessels/*/young_modulus", 1.1)
    r = hemoloop.run(m, progress=False, threads=1, **COARSE)
    py_dir = r.write(os.path.join(scratch, "py"))
    cli_dir = os.path.join(scratch, "cli")
    code, _, err = cli("run", CCA, "--scale", "vessels/*/young_modulus=1.1", "--dx", 0.01, "--cycles", 2, "--tol", 1e-9,
                       "-j", 1, "-q", "--out", cli_dir)
    assert code == 0, err
    assert sorted(os.listdir(py_dir)) == sorted(n for n in os.listdir(cli_dir) if not n.startswith("."))
    for name in ("probes.csv", "beds.csv", "heart.csv"):
        if os.path.exists(os.path.join(cli_dir, name)):
            with open(os.path.join(py_dir, name), "rb") as a, open(os.path.join(cli_dir, name), "rb") as b:
                assert a.read() == b.read(), name
    with h5py.File(os.path.join(py_dir, "results.h5")) as a, h5py.File(os.path.join(cli_dir, "results.h5")) as b:
        names = []
        a.visit(lambda n: names.append(n) if isinstance(a[n], h5py.Dataset) else None)
        assert names
        for n in names:
            assert np.array_equal(a[n][()], b[n][()]), n
    py_s, cli_s = read_json(os.path.join(py_dir, "summary.json")), read_json(os.path.join(cli_dir, "summary.json"))
    py_s.pop("model_file"), cli_s.pop("model_file")
    for o in py_s["overrides"] + cli_s["overrides"]:
        o.pop("origin")  # "python" and "command line"
    assert without_timings(py_s) == without_timings(cli_s)


def test_result_accessors(scratch):
    r = hemoloop.run(hemoloop.Model.load(CCA), progress=False, out=os.path.join(scratch, "out"), **COARSE)
    assert r.summary["status"] == "completed" and r.summary["cycles"] == 2
    p = r.probes
    assert isinstance(p, pd.DataFrame) and list(p.columns) == ["probe", "t_s", "P_Pa", "Q_m3_s", "A_m2"]
    assert p.equals(pd.read_csv(os.path.join(r.out, "probes.csv")))
    v = r.vessel("cca")
    with h5py.File(os.path.join(r.out, "results.h5")) as f:
        assert np.array_equal(v.t, f["time_s"][:])
        assert np.array_equal(v.P, f["vessels/P"][0]) and np.array_equal(v.Q, f["vessels/Q"][0])
        assert np.array_equal(v.A, f["vessels/A"][0])
    assert v.P.shape == (3, len(v.t)) and v.at("midpoint")["P"] is not None
    assert np.array_equal(r.J, np.asarray(r.summary["J"])) and len(r.J) == 1
    assert r.beds.empty and r.heart.empty  # a single artery: no beds, no heart
    with pytest.raises(KeyError, match="did you mean"):
        r.vessel("cac")
    assert "report.html" in r.files()


def test_whole_body_beds_and_heart():
    # The built-in body on a coarse grid (1 cm), 2 cycles: the 0D tables are there.
    r = hemoloop.run(hemoloop.Model.builtin(), progress=False, threads=2, dx=0.01, cycles=2, tol=1e-9)
    assert set(r.beds["bed"]) == {b["id"] for b in read_json(BODY)["beds"]}
    assert "P_lv_Pa" in r.heart.columns
    assert r.summary["cardiac_output_l_min"] > 0
    # The CSVs sample every csv_interval_s (the built-in body: 1 ms), results.h5 every
    # output_interval_s (0.5 ms): the CSVs are results.h5's every second sample, the same doubles
    # (an inlet or midpoint probe is the h5 site itself; an outlet probe is interpolated at x = L,
    # the outlet node, to round-off).
    body = read_json(BODY)
    every = round(body["run"]["csv_interval_s"] / body["run"]["output_interval_s"])
    assert every == 2 and r.summary["csv_interval_s"] == pytest.approx(body["run"]["csv_interval_s"], rel=1e-12)
    ids = [v["id"] for v in body["vessels"]]
    # Read back exactly (pandas' default parser may miss the last bit of a shortest-form double).
    exact = {n: pd.read_csv(os.path.join(r.out, n), float_precision="round_trip")
             for n in ("beds.csv", "heart.csv", "probes.csv")}
    with h5py.File(os.path.join(r.out, "results.h5")) as f:
        t = f["time_s"][:]
        beds = [b.decode() for b in f["beds/id"][:]]
        for b in (0, len(beds) - 1):
            rows = exact["beds.csv"][exact["beds.csv"]["bed"] == beds[b]]
            np.testing.assert_allclose(rows["t_s"].to_numpy(), t[::every], rtol=0, atol=1e-9)
            np.testing.assert_array_equal(rows["P_cp_Pa"].to_numpy(), f["beds/P"][b, 1, ::every])
        np.testing.assert_array_equal(exact["heart.csv"]["P_lv_Pa"].to_numpy(), f["heart/P"][3, ::every])
        site = {"in": 0, "mid": 1, "out": 2}
        for probe in body["probes"]:
            v, tag = probe["name"].rsplit("_", 1)
            p = exact["probes.csv"]
            got = p[p["probe"] == probe["name"]]["P_Pa"].to_numpy()
            want = f["vessels/P"][ids.index(v), site[tag], ::every]
            assert got.shape == want.shape, probe["name"]
            np.testing.assert_allclose(got, want, rtol=1e-12, atol=0, err_msg=probe["name"])


def test_solutes_added_from_python_arrive_as_a_table():
    # A uniform tracer added with Model.add (as a scenario's "add"): solutes.csv as a DataFrame,
    # uniform to round-off at every site (transport keeps a uniform concentration uniform), its
    # amount conserved up to the flow solver's own volume imbalance, reported beside it.
    m = hemoloop.Model.builtin().add("solutes", {"id": "tracer", "unit": "mmol/L", "initial": 2.0})
    r = hemoloop.run(m, progress=False, threads=2, dx=0.01, cycles=1, tol=1e-9)
    s = r.solutes
    assert list(s.columns) == ["probe", "t_s", "solute", "c"] and set(s["solute"]) == {"tracer"}
    assert {"aortic_root", "lv", "pcp", "1_mid"} <= set(s["probe"])
    assert np.abs(s["c"] - 2.0).max() < 1e-12
    mb = r.summary["transport"]["solutes"]["tracer"]["mass_balance"]
    assert mb["unit"] == "mmol" and mb["relative_error"] < 1e-12
    assert abs(mb["final"] - mb["initial"] - mb["volume_imbalance"]) < 1e-9 * mb["initial"]
    assert r.summary["blood_volume_ml"]["total_end"] > 4900


def test_temporary_folder_is_removed_with_the_result():
    r = hemoloop.run(CCA, progress=False, **COARSE)
    out = r.out
    assert os.path.exists(out)
    del r
    import gc
    gc.collect()
    assert not os.path.exists(out)


def test_errors_arrive_with_the_clis_message(cli, scratch):
    # An invalid model: ModelError, the CLI's exit 1 and its message.
    m = hemoloop.Model.load(CCA).set("vessels/*/length", -1.0)
    with pytest.raises(hemoloop.ModelError) as err:
        hemoloop.run(m, progress=False)
    code, _, stderr = cli("run", CCA, "--set", "vessels/*/length=-1.0", "-q", "--out", os.path.join(scratch, "bad"))
    assert code == 1 and "error: " + str(err.value) + "\n" in stderr
    # An option the model cannot take: OptionError (exit 2).
    with pytest.raises(hemoloop.OptionError) as err:
        hemoloop.run(CCA, progress=False, dx=100.0)
    code, _, stderr = cli("run", CCA, "--dx", 100, "-q", "--out", os.path.join(scratch, "dx"))
    assert code == 2 and "error: " + str(err.value) + "\n" in stderr
    with pytest.raises(hemoloop.OptionError, match="--cfl = 5 must be in"):
        hemoloop.run(CCA, progress=False, cfl=5.0)  # the CLI's parser refuses it before the run
    # A folder holding another run's results: RunError (exit 4), never a crash.
    out = os.path.join(scratch, "taken")
    hemoloop.run(CCA, progress=False, out=out, **COARSE)
    with pytest.raises(hemoloop.RunError) as err:
        hemoloop.run(CCA, progress=False, out=out, **COARSE)
    assert err.value.code == 4 and out in str(err.value)


def test_a_failed_run_is_a_runerror(scratch):
    # The benchmark's pulse reversed and 10^4 times larger sucks the tube empty: the inlet's end
    # solve finds no state and the run stops (the CLI's exit 3).
    m = hemoloop.Model.load(PULSE).scale("boundaries/*/flow/gaussian/peak", -1e4)
    with pytest.raises(hemoloop.RunError, match="did not converge") as err:
        hemoloop.run(m, progress=False, duration=0.2, out=os.path.join(scratch, "failed"))
    assert err.value.code == 3 and err.value.out == os.path.join(scratch, "failed")
    assert read_json(os.path.join(scratch, "failed", "summary.json"))["status"] == "failed"


def test_the_gil_is_released_while_running():
    ticks = []
    running = threading.Event()

    def counter():
        running.wait()
        while running.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.001)

    t = threading.Thread(target=counter)
    t.start()
    running.set()
    start = time.monotonic()
    hemoloop.run(CCA, progress=False, threads=1, dx=0.001, cycles=10, tol=1e-12)
    elapsed = time.monotonic() - start
    running.clear()
    t.join()
    during = [x for x in ticks if start < x < start + elapsed]
    # A thread that held the GIL for the run would let the counter tick only at its end.
    assert elapsed > 0.3 and len(during) > 0.3 * elapsed / 0.002, (elapsed, len(during))


def test_ctrl_c_raises_keyboardinterrupt_and_keeps_the_checkpoint(scratch):
    # The built-in body on a coarse grid, to 500 cycles; SIGINT to this process as soon as the
    # first cycle's checkpoint is there (a Ctrl-C at the terminal sends the same signal).
    out = os.path.join(scratch, "interrupted")
    checkpoint = os.path.join(out, "checkpoint.bin")
    sent = []

    def interrupt_after_first_cycle():
        deadline = time.monotonic() + 300
        while not os.path.exists(checkpoint) and time.monotonic() < deadline:
            time.sleep(0.05)
        sent.append(time.monotonic())
        os.kill(os.getpid(), signal.SIGINT)

    t = threading.Thread(target=interrupt_after_first_cycle, daemon=True)
    t.start()
    with pytest.raises(KeyboardInterrupt) as err:
        hemoloop.run(hemoloop.Model.builtin(), progress=False, out=out, threads=2, dx=0.01, cycles=500, tol=1e-12)
    stopped = time.monotonic()
    t.join()
    assert sent and stopped - sent[0] < 30  # stopped at the next coupling step, not after 500 cycles
    assert out in str(err.value) and "resume" in str(err.value)
    assert read_json(os.path.join(out, "status.json"))["status"] == "interrupted"
    assert os.path.exists(checkpoint)
    s = read_json(os.path.join(out, "summary.json"))
    assert s["status"] == "interrupted" and s["cycles"] >= 1


def test_summary_records_the_scenarios_and_overrides_in_the_order_given(scratch):
    scenario = os.path.join(scratch, "stiff.json")
    with open(scenario, "w") as f:
        json.dump({"description": "a stiffer carotid, for this test", "source": "none: a test scenario",
                   "operations": [{"scale": "vessels/cca/young_modulus", "factor": 1.5}]}, f)
    m = hemoloop.Model.load(CCA).set("vessels/cca/radius", 3.1, unit="mm").apply(scenario).scale("vessels/cca/length", 1.1)
    s = hemoloop.run(m, progress=False, **COARSE).summary
    assert [o["path"] for o in s["overrides"]] == ["vessels/cca/radius", "vessels/cca/young_modulus", "vessels/cca/length"]
    assert [o["origin"] for o in s["overrides"]] == ["python", "scenario " + scenario, "python"]
    assert s["overrides"][0]["new"] == pytest.approx(3.1e-3, rel=1e-15)  # the file is in m
    assert s["scenarios"] == [{"file": scenario, "description": "a stiffer carotid, for this test",
                               "source": "none: a test scenario"}]


def test_resume_of_a_completed_run_gives_its_results(scratch):
    out = os.path.join(scratch, "done")
    first = hemoloop.run(CCA, progress=False, out=out, **COARSE)
    again = hemoloop.run(None, resume=out, progress=False)  # the checkpoint's model and options
    assert again.summary == first.summary and again.out == first.out
