"""The seat study on draws of an identified subject (fesmsk.studies.seat_uncertainty).

References: the identification's own Anderson block (params.json, computed by
steps.identify_muscle) for the recomputation of a drawn block; the nominal seat study for a
zero covariance (every draw is then the identified subject)."""

import copy
import json
import subprocess
import sys

import numpy as np
import pytest

from fesmsk.studies.specs import IdentifiedSubject, SeatStudy

COARSE = {"seat_step_cm": 2.0, "crank_step_cm": 2.0, "trunk_step_rad": 0.1}


def _study(params, doc=None, **kw):
    from fesmsk.design.seat.config import options_from_mapping
    opts = options_from_mapping({"subject": {"params_file": str(params), "name": "S001"},
                                 "grid": COARSE, "methods": [1], "figures": False,
                                 "sensitivity": False})
    ident = IdentifiedSubject(doc, "doc") if doc is not None else \
        IdentifiedSubject.from_file(params)
    return SeatStudy(subjects=tuple(opts.subjects.values()), grid=opts.spec, methods=(1,),
                     figures=False, sensitivity=False, identified=ident, **kw)


def test_recomputed_anderson_block_equals_the_identifications(identified):
    """anderson_block on the undrawn record gives the block the identification wrote."""
    from fesmsk.studies.seat_uncertainty import anderson_block
    doc = json.loads(identified[1].read_text())
    for muscle, rec in doc["muscles"].items():
        got = anderson_block(muscle, rec)
        a = rec["anderson"]
        assert got["T_MAX_Nm"] == pytest.approx(a["T_MAX_Nm"]["estimate"], rel=1e-6)
        assert got["a_max_N_per_s"] == pytest.approx(a["a_max_N_per_s"]["estimate"], rel=1e-6)
        assert np.degrees(got["theta0_rad"]) == pytest.approx(a["theta0_deg"]["estimate"],
                                                              abs=1e-5)
        assert np.degrees(got["delta_theta_rad"]) == pytest.approx(
            a["delta_theta_deg"]["estimate"], abs=1e-5)


def test_zero_covariance_draws_reproduce_the_seat_optimum(identified):
    """Σ = 0 and zero ω standard errors: every draw is the identified subject, so every
    draw's optimum is the nominal grid point and its refinement the nominal one (to the
    round-off of the recomputed blocks, ~1e-8 relative)."""
    doc = copy.deepcopy(json.loads(identified[1].read_text()))
    for rec in doc["muscles"].values():
        rec["covariance"]["matrix"] = np.zeros_like(rec["covariance"]["matrix"]).tolist()
        for k in ("omega1_rad_per_s", "omega2_rad_per_s"):
            if isinstance(rec["anderson"].get(k), dict):
                rec["anderson"][k]["se"] = 0.0
    res = _study(identified[1], doc, uncertainty_draws=3, uncertainty_seed=2).run(workers=1)
    u = res.uncertainty["summary"]["methods"]["1"]
    assert res.uncertainty["summary"]["failed"] == 0
    assert u["probability_same_optimum"] == 1.0
    for k in ("l_x_m", "l_y_m", "l_cr_m", "q_tr_rad", "psi"):
        m, nom = u["metrics"][k], u["nominal"][k]
        assert m["low"] == pytest.approx(nom, rel=1e-6, abs=1e-7), k
        assert m["high"] == pytest.approx(nom, rel=1e-6, abs=1e-7), k


def test_seat_study_uncertainty_cli(identified, tmp_path):
    """`fesmsk seat-study --params P --uncertainty N`: the block, the draws table, the figure;
    the draws move the optimum (a real covariance) and a bad use is one line."""
    out = tmp_path / "seat"
    cmd = [sys.executable, "-m", "fesmsk.cli", "seat-study", "--params", str(identified[1]),
           "--seat-step-cm", "2", "--crank-step-cm", "2", "--trunk-step-rad", "0.1",
           "--methods", "1", "--no-sensitivity", "--uncertainty", "6", "--workers", "1",
           "--quiet", "--out", str(out)]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    s = json.loads((out / "summary.json").read_text())["uncertainty"]
    assert s["draws"] == 6 and s["failed"] == 0
    m = s["methods"]["1"]["metrics"]
    assert m["psi"]["low"] < m["psi"]["high"]            # the identified T_MAX varies
    assert m["psi"]["low"] <= s["methods"]["1"]["nominal"]["psi"] * 1.2
    rows = (out / "uncertainty_draws.csv").read_text().splitlines()
    assert len(rows) == 1 + 6
    assert (out / "uncertainty.png").stat().st_size > 10_000
    bad = subprocess.run([sys.executable, "-m", "fesmsk.cli", "seat-study", "--height-m",
                          "1.8", "--mass-kg", "75", "--sex", "male", "--uncertainty", "3",
                          "--out", str(tmp_path / "bad")], capture_output=True, text=True,
                         timeout=120)
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "--params" in bad.stderr
