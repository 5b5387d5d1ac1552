"""The population campaign (fesmsk.studies.population, pipelines/population/run.py).

References: the synthetic truth written by the generator (``ding2007.simulate``, an
independent integrator) for the identified parameters; the stated population model's own
mean and SD (a 2.5 SD clip moves a normal's SD by 3.7 %, its mean not at all) for the draws;
file modification times for "a rerun redoes nothing finished".
"""

import csv
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from fesmsk.studies.population import PopulationModel, run_population

ROOT = Path(__file__).resolve().parents[1]


def test_population_model_draws_match_the_stated_distribution():
    pm = PopulationModel()
    rng = np.random.default_rng(0)
    d = [pm.draw(rng) for _ in range(20000)]
    fem = np.array([x["sex"] == "female" for x in d])
    h = np.array([x["height_m"] for x in d])
    bmi = np.array([x["mass_kg"] / x["height_m"] ** 2 for x in d])
    assert fem.mean() == pytest.approx(0.5, abs=0.015)          # binomial 3.5 sigma
    for sex, (mu, sd) in (("female", pm.height_female_m), ("male", pm.height_male_m)):
        hs = h[fem == (sex == "female")]
        assert hs.mean() == pytest.approx(mu, abs=0.003)
        # a normal clipped at +-2.5 SD has SD 0.963 sd (truncation to the bounds' mass)
        assert hs.std() == pytest.approx(0.963 * sd, rel=0.04)
    assert bmi.min() >= 18.5 - 0.1 and bmi.max() <= 35.0 + 0.1
    assert np.median(bmi) == pytest.approx(24.5, abs=0.2)


def _rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_campaign_on_a_pool_resumes_and_keeps_failures(tmp_path):
    out = tmp_path / "pop"
    rows = run_population(3, out, workers=2, stages=("synth", "identify"), progress=False)
    assert [r["status"] for r in rows["identify"]] == ["ok"] * 3
    for r in rows["identify"]:
        # identified against the generator's truth (independent integrator)
        for m in ("quadriceps", "hamstrings"):
            assert abs(r[f"{m}_tau1_s_error_rel"]) < 0.05
            assert abs(r[f"{m}_km_error_rel"]) < 0.10
        assert r["quality"] == "ok"
    t = _rows(out / "tables" / "identify.csv")
    assert [r["subject"] for r in t] == ["P00001", "P00002", "P00003"]
    summ = json.loads((out / "summary.json").read_text())
    assert summ["stages"]["identify"]["counts"] == {"ok": 3}
    assert summ["identification_error"]["quadriceps_km"]["n"] == 3
    for png in ("identification_errors.png", "quality_status.png"):
        assert (out / png).stat().st_size > 5000
    # resume: one subject's identification lost (as if killed), another's data corrupted
    mtimes = {p: p.stat().st_mtime_ns for p in (out / "rows").rglob("*.json")}
    (out / "rows" / "identify" / "P00002.json").unlink()
    shutil.rmtree(out / "identify" / "P00002")
    (out / "rows" / "identify" / "P00003.json").unlink()
    torque = out / "data" / "P00003" / "torque.csv"
    torque.write_text(torque.read_text().replace(",", ";", 50))
    rows2 = run_population(3, out, workers=2, stages=("synth", "identify"), progress=False)
    st = {r["subject"]: r for r in rows2["identify"]}
    assert st["P00001"]["status"] == st["P00002"]["status"] == "ok"
    assert st["P00003"]["status"] == "failed" and st["P00003"]["reason"]
    for p, t0 in mtimes.items():       # nothing finished was redone
        if p.name not in ("P00002.json", "P00003.json") or "synth" in p.parts:
            assert p.stat().st_mtime_ns == t0, p
    assert st["P00002"]["quadriceps_tau1_s"] == pytest.approx(
        rows["identify"][1]["quadriceps_tau1_s"], rel=1e-12)        # same data, same fit


def test_cli_runs_every_stage_for_one_subject(tmp_path):
    out = tmp_path / "pop1"
    env = {**os.environ, "FESMSK_CODEGEN": "off"}
    r = subprocess.run([sys.executable, "pipelines/population/run.py", "--subjects", "1",
                        "--workers", "0", "--out", str(out), "--no-progress"], cwd=ROOT,
                       env=env, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    seat = _rows(out / "tables" / "seat.csv")[0]
    pat = _rows(out / "tables" / "pattern.csv")[0]
    assert seat["status"] == pat["status"] == "ok"
    # the seat optimum lies inside Jafari's bounds (l_cr 10-40 cm, l_x <= l_th + l_l - l_cr)
    assert 0.10 <= float(seat["l_cr_m"]) <= 0.40
    assert pat["ipopt_status"] == "Solve_Succeeded"
    # a weak synthetic subject cannot hold 4.4 rad/s on the trainer; it must get close
    assert 3.0 < float(pat["cadence_achieved_rad_s"]) < 4.6
    for m in ("quadriceps_r", "hamstrings_r"):
        assert 0.0 < float(pat[f"mean_pulse_width_us_{m}"]) <= 600.0
    for png in ("seat_vs_height.png", "pulse_widths.png"):
        assert (out / png).is_file()
    # the pattern ran on the cycle at the seat optimum: Jafari's (l_x, l_y, l_cr, q_tr) are
    # the plant's (seat_x, seat_y, crank length, trunk angle)
    summ = json.loads((out / "pattern" / "P00001" / "summary.json").read_text())
    g = summ["geometry"]
    for a, b in (("seat_x_m", "l_x_m"), ("seat_y_m", "l_y_m"), ("crank_length_m", "l_cr_m"),
                 ("trunk_rad", "q_tr_rad")):
        assert g[a] == pytest.approx(float(seat[b]), rel=1e-9, abs=1e-12)   # CSV: 10 digits
    # the same leg in both models: the seat study's closed-form knee range (law of cosines on
    # its segment lengths, constraints.knee_flexion_range) against the knee angles of the
    # Pinocchio plant's optimal motion (motion.mot, sampled every 1/35 s over ~2 revolutions:
    # ~7 deg of crank, so the sampled extremes are within ~1.5 deg of the true ones)
    from fesmsk.design.seat.config import options_from_mapping
    from fesmsk.design.seat.constraints import knee_flexion_range
    params = out / "identify" / "P00001" / "params.json"
    subj = options_from_mapping({"subject": {"params_file": str(params), "name": "P"}}) \
        .subjects["P"]
    lo, hi = np.degrees(knee_flexion_range(subj.thigh_m, subj.leg_m, float(seat["l_cr_m"]),
                                           float(seat["l_x_m"]), float(seat["l_y_m"])))
    mot = (out / "pattern" / "P00001" / "motion.mot").read_text().splitlines()
    head = mot.index("endheader") + 1
    cols = mot[head].split("\t")
    knee = -np.array([float(r.split("\t")[cols.index("knee_angle_r")]) for r in mot[head + 1:]])
    assert knee.max() <= hi + 1e-6 and knee.min() >= lo - 1e-6
    assert knee.max() == pytest.approx(hi, abs=1.5) and knee.min() == pytest.approx(lo, abs=1.5)
    assert hi <= float(seat["knee_flexion_max_deg"]) + 1e-6   # the URDF limit (SLSQP tol)


def _free_port():
    import socket
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_campaign_on_a_separate_scheduler_and_two_worker_processes(tmp_path):
    """``dask scheduler`` and two ``dask worker`` processes on loopback (the multi-machine
    deployment of docs/population.md on one host): the campaign gives the rows of an
    in-process run."""
    pytest.importorskip("distributed")
    port = _free_port()
    addr = f"tcp://127.0.0.1:{port}"
    env = {**os.environ, "FESMSK_CODEGEN": "off", "OMP_NUM_THREADS": "1"}
    procs = [subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler",
                               "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
                              env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        for i in range(2):
            procs.append(subprocess.Popen(
                [sys.executable, "-m", "distributed.cli.dask_worker", addr, "--nthreads", "1",
                 "--host", "127.0.0.1", "--no-dashboard", "--name", f"w{i}",
                 "--local-directory", str(tmp_path / f"w{i}")],
                env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        from distributed import Client
        with Client(addr, timeout=60) as c:
            c.wait_for_workers(2, timeout=60)
        rows = run_population(1, tmp_path / "cluster", scheduler=addr,
                              stages=("synth", "identify"), progress=False)
    finally:
        for p in procs:
            p.terminate()
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
    ref = run_population(1, tmp_path / "local", workers=0, stages=("synth", "identify"),
                         progress=False)
    for a, b in zip(rows["identify"], ref["identify"]):
        assert a["status"] == b["status"] == "ok"
        for k in ("quadriceps_tau1_s", "quadriceps_km", "hamstrings_tau2_s"):
            assert a[k] == pytest.approx(b[k], rel=1e-9)     # same data, same fit anywhere
