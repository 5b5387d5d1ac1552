"""The README's commands, exactly as written there, with asserted outcomes.

The commands are read from README.md (the main job of its first block, then every line of
the "main commands" block), run in order in a scratch folder (``models/`` linked to the
shipped data), and each is checked against what the README says it does: solver statuses,
targets met within the stated tolerances, cadence and ripple ranges, files a user opens. A
refactor that breaks a documented command fails here, not on a user's machine.
"""

import csv
import json
import math
import os
import re
import shlex
from pathlib import Path

import pytest

from fesmsk.cli import main

ROOT = Path(__file__).resolve().parents[1]


def _commands():
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    blocks = re.findall(r"```bash\n(.*?)```", text, flags=re.S)
    main_job = blocks[0].strip().split("&& ")[-1]
    lines = blocks[2].replace("\\\n", " ").splitlines()
    return [main_job] + [ln.strip() for ln in lines if ln.strip().startswith("fesmsk ")]


COMMANDS = _commands()


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    d = tmp_path_factory.mktemp("readme")
    (d / "models").symlink_to(ROOT / "models")
    old = os.getcwd()
    os.chdir(d)
    yield d
    os.chdir(old)


def _rows(path):
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def _check(argv, d: Path):
    """Outcome checks per command (what the README promises)."""
    cmd = argv[0] if argv[0] not in ("model", "muscle", "data") else " ".join(argv[:2])
    out = Path(argv[argv.index("--out") + 1]) if "--out" in argv else None
    if cmd == "seat-study":
        rows = _rows(out / "optimum.csv")
        n_subjects = 6 if "--subjects" in argv else 1
        assert len(rows) == 2 * n_subjects                  # Method 1 and 2 per subject
        _check_seat_readings(argv, rows, _rows(out / "postures.csv"))
    elif cmd == "run":                     # reproduces the folder its spec.json is from
        src = Path(argv[1]).parent
        for table in ("trajectory.csv",):
            a, b = _rows(src / table), _rows(out / table)
            assert len(a) == len(b) > 0 and a[0].keys() == b[0].keys()
            for ra, rb in zip(a, b):   # to 1e-9 relative (the simulator is deterministic)
                assert all(abs(float(ra[k]) - float(rb[k])) <= 1e-9 * max(1.0, abs(float(ra[k])))
                           for k in ra)
        assert (out / "spec.json").read_text() == (src / "spec.json").read_text()
    elif cmd == "model build":
        assert (out / "model.json").is_file()
    elif cmd == "view":
        html = Path(argv[argv.index("--html") + 1]).read_text(encoding="utf-8")
        assert len(html) > 1_000_000 and "set_animation" in html
        if "optimal" in argv[1]:                            # muscle paths drawn per frame
            from fesmsk.viz.result_view import result_scene
            sc = result_scene(argv[1])
            n = sc["qs"].shape[0]
            assert {"vasti_r", "rect_fem_l", "hamstrings_r"} <= set(sc["lines"])
            assert all(p.shape[0] == n and v.shape == (n,) for p, v in sc["lines"].values())
            assert max(float(v.max()) for _, v in sc["lines"].values()) == pytest.approx(1.0)
    elif cmd == "muscle simulate":
        force = [float(r["force_N"]) for r in _rows(out)]
        # Ding 2007 averages, 33 Hz, 400 µs: 161.38 N at 1 s (docs/muscles.md)
        assert 150.0 < max(force) < 175.0
    elif cmd == "muscle moment-arms":
        assert len(_rows(out)) > 10
    elif cmd == "data synth":
        assert sorted(p.name for p in out.iterdir() if p.is_dir()) == ["S001", "S002", "S003"]
    elif cmd == "identify":
        assert [r["status"] for r in _rows(out / "summary.csv")] == ["ok"] * 3
    elif cmd == "simulate" and "ramos2017" in argv:
        # Ramos 2017 protocol: QH-PI 2's RMSE 0.10 rad/s at 200 deg/s (sec. 5.3.2) is the bar
        s = json.loads((out / "summary.json").read_text())
        w = s["metrics"]["windows"]
        assert [(x["t0_s"], x["t1_s"]) for x in w] == [(14.0, 19.0), (24.0, 29.0)]
        assert all(x["rmse_rad_s"] <= 0.10 for x in w), w
        assert abs(w[0]["mean_rpm"] - 200 / 6) < 0.5 and abs(w[1]["mean_rpm"] - 50.0) < 0.5
        assert 0.0 < w[0]["efficiency_pct"] < 40.0          # Umberger 2003, Ramos ~10-20 %
        assert "Table 5.3 QHG-PI" in s["controller"]["source"]
    elif cmd == "tune":
        import yaml
        best = yaml.safe_load((out / "best.yaml").read_text())
        ev = _rows(out / "evaluations.csv")
        fits = [float(r["fitness_rad"]) for r in ev]
        assert len(ev) == 8 and best["fitness_rad"] == pytest.approx(min(fits))
        assert best["fitness_rad"] <= fits[0] + 1e-9            # no worse than the seed
        assert (out / "best" / "summary.json").is_file() and (out / "convergence.png").is_file()
    elif cmd == "design-study":
        rows = _rows(out / "pareto.csv")
        assert rows and (out / "pareto.png").is_file()
        for r in rows:
            assert 0.0 < float(r["efficiency_pct"]) < 100.0 and float(r["cadence_error_pct"]) >= 0
    elif cmd == "simulate" and "rowing" in argv:
        # Ramos 2017 Fig. 6.5 at 0.75: 23.86 strokes/min, 0.88 m/s; real FES rowing 24-28
        # strokes/min (Davoodi 2002); fesmsk's documented run: 25.92, 1.15 m/s (docs/rowing.md)
        m = json.loads((out / "summary.json").read_text())["metrics"]
        assert 20.0 <= m["strokes_per_min"] <= 30.0 and m["stalls"] == 0
        assert 0.8 < m["max_seat_velocity_m_s"] < 1.4
        assert m["nonzero_mean_activation"]["quadriceps"] == pytest.approx(0.75)
        for f in ("trajectory.csv", "motion.mot", "simulation.png"):
            assert (out / f).is_file()
    elif cmd == "optimise" and "rowing" in argv:
        s = json.loads((out / "summary.json").read_text())
        assert s["ipopt_status"] in ("Solve_Succeeded", "Solved_To_Acceptable_Level")
        tg = s["targets"]
        assert tg["target_met"] and tg["stroke_rate_spm_achieved"] == pytest.approx(24.0)
        assert abs(tg["seat_travel_m_achieved"] - 0.30) <= 0.05 * 0.30
        # the goal: below Ramos's best controller's nonzero means (ATT+OSC, sec.
        # 6.2.3: quadriceps 0.23, hamstrings 0.29)
        nz = s["metrics"]["nonzero_mean_activation"]
        assert nz["quadriceps"] < 0.23 and nz["hamstrings"] < 0.29
        assert s["forward_replay"]["max_abs_seat"] < 2e-3      # RK4 replay of the optimum
        for f in ("trajectory.csv", "motion.mot", "optimal.png"):
            assert (out / f).is_file()
    elif cmd == "simulate":
        m = json.loads((out / "summary.json").read_text())["metrics"]
        ref = float(argv[argv.index("--cadence-rpm") + 1])
        if "--params" not in argv:
            assert abs(m["mean_rpm"] - ref) < 1.5 and m["rmse_rpm"] < 3.0
            assert m["cadence_ripple_rpm"] < 10.0           # published FES cycling: ±5 rpm
        else:                                               # the weak identified S001
            assert 20.0 < m["mean_rpm"] < ref + 1.5
        assert (out / "motion.mot").is_file() and (out / "activations.sto").is_file()
    elif cmd == "optimise":
        s = json.loads((out / "summary.json").read_text())
        assert s["ipopt_status"] in ("Solve_Succeeded", "Solved_To_Acceptable_Level")
        tg = s["targets"]
        if "--params" in argv:
            assert 3.0 < tg["cadence_achieved_rad_s"] < 3.6
        elif "--periodic" in argv:
            assert s["revolutions"] == pytest.approx(1.0, abs=1e-6)
            assert tg["target_met"]
        else:                                               # C25 3 s: 1 % cadence, 2 % power
            assert tg["target_met"] and abs(tg["cadence_error_rel"]) <= 0.01
            assert abs(tg["power_error_rel"]) <= 0.02
            assert s["metrics_steady"]["cadence_ripple_rpm"] < 10.0
        for f in ("controls.csv", "trajectory.csv", "motion.mot", "controls.sto",
                  "activations.sto", "optimal.png"):
            assert (out / f).is_file()
    else:  # pragma: no cover - a new README command needs its check here
        raise AssertionError(f"no outcome check for README command {cmd!r}")
    if cmd in ("simulate", "optimise") and "--params" in argv:
        # height, mass and sex come from the identification's subject when not given
        ident = json.loads(Path(argv[argv.index("--params") + 1]).read_text())["subject"]
        used = json.loads((out / "summary.json").read_text())["subject"]
        for k in ("height_m", "mass_kg", "sex"):
            assert used[k] == ident[k], k


def _seat_subjects(argv):
    """(name -> (l_th, l_l, knee lobes)) from Jafari's Tables I-II (or Winter fractions of a
    person's height with the young Table II column of the same sex), read here from the YAML."""
    import yaml
    table = yaml.safe_load((ROOT / "models/subjects/jafari2022.yaml").read_text())["subjects"]

    def lobes(rec):    # θ0 ± Δθ/2 with Δθ = π / Table II's third row (knee groups only)
        return [(g["theta0_rad"] - math.pi / g["pi_over_delta_theta_per_rad"] / 2,
                 g["theta0_rad"] + math.pi / g["pi_over_delta_theta_per_rad"] / 2)
                for k, g in rec["muscles"].items() if k in ("quad", "hams")]
    if "--subjects" in argv:
        return {n: (r["l_th_cm"] / 100, r["l_l_cm"] / 100, lobes(r)) for n, r in table.items()}
    h = float(argv[argv.index("--height-m") + 1])
    young = {"male": "S1", "female": "S2"}[argv[argv.index("--sex") + 1]]
    return {"subject": (0.245 * h, 0.285 * h, lobes(table[young]))}   # Winter 2009


def _check_seat_readings(argv, rows, postures):
    """The default study's optimum under the paper's readings (docs/seat_study.md).

    The continuous optimum sits where the hip-pedal distance l_b spans exactly the allowed
    range: max l_b at the 165 deg knee extension, min l_b at the nearest knee-lobe edge (law
    of cosines), so the longest crank is l_cr* = (l_b(165°) - l_b(edge)) / 2 and, on the 1 cm
    grid, the optimum takes floor(l_cr*) and d + l_cr within one grid step of l_b(165°). (The
    paper's published optimum rows are withheld from the seed; these are analytic checks.)
    """
    subjects = _seat_subjects(argv)
    for r, post in zip(rows, postures):
        th, ll, lobes = subjects[r["subject"]]
        lb = lambda flex: math.sqrt(th * th + ll * ll + 2 * th * ll * math.cos(flex))
        edge = min(hi for _, hi in lobes)
        lcr_star = (lb(math.radians(15.0)) - lb(edge)) / 2
        assert float(r["l_cr_cm"]) == math.floor(100 * lcr_star), r
        d_plus = (float(r["d_cm"]) + float(r["l_cr_cm"])) / 100
        assert lb(math.radians(15.0)) - 0.01 < d_plus <= lb(math.radians(15.0)) + 1e-9, r
        assert float(post["knee_flexion_max_deg"]) < math.degrees(edge)


@pytest.mark.parametrize("command", COMMANDS, ids=[c[:70] for c in COMMANDS])
def test_readme_command(command, workdir):
    argv = shlex.split(command)[1:]
    assert main(argv) == 0, command
    _check(argv, workdir)


def test_readme_python_example(capsys):
    """The README's Python example runs and prints what its comment says: Ramos 2017's
    protocol with the verified PI default, RMSE below 0.10 rad/s at 200 deg/s (the issue's
    target; docs/control.md measures 0.068)."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert blocks, "the README has a Python example"
    exec(compile(blocks[0], "README.md", "exec"), {})          # noqa: S102 - our own README
    rmse = float(capsys.readouterr().out.strip().splitlines()[-1])
    assert 0.03 < rmse <= 0.10, rmse
