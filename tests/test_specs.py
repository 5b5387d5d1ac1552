"""Run specs as data (fesmsk.io.specs, fesmsk.studies.specs): round trips, one-line errors
naming the field, and ``fesmsk run DIR/spec.json`` reproducing DIR's tables.

Expected values: a round trip must return an equal spec (dataclass equality, field by
field); a rerun must reproduce the first run's numbers (the simulator is deterministic, so
to 1e-9 relative; the files are compared as parsed numbers, not only as bytes).
"""

from __future__ import annotations

import csv
import dataclasses
import json
import math
from pathlib import Path

import pytest

from fesmsk.cli import main
from fesmsk.errors import InputError
from fesmsk.io.specs import dumps, from_json, loads, read_spec, registered, to_json
from fesmsk.studies.specs import (ControllerSpec, CycleSpec, CyclingRun, PredictiveStudy,
                                  ReferenceSpec, RowingControllerSpec, RowingRun, RowingSpec,
                                  StrokeStudy, SubjectSpec, TuningStudy)

SUBJECT = SubjectSpec(height_m=1.75, mass_kg=70.0, sex="male")


def _variants():
    base = CyclingRun(subject=SUBJECT, reference=ReferenceSpec(cadence_rpm=35.0),
                      duration_s=2.0)
    yield base
    yield CyclingRun(subject=SUBJECT)                                   # all defaults
    yield dataclasses.replace(base, controller=ControllerSpec(law="fuzzy", kp=0.5, ts_s=0.05,
                                                              sensor="rothe", seed=7))
    yield dataclasses.replace(base, ergometer=CycleSpec(preset="coelho2025_tricycle",
                                                        seat_x_m=0.7, flywheel=False,
                                                        vehicle="road", fes_strength=0.3))
    yield dataclasses.replace(base, disturbances=("noise=3", "load", "fatigue=riener"),
                              controller=ControllerSpec(tuned={"controller": "pi", "kp": 0.4,
                                                               "windows_deg": {
                                                                   "quadriceps": [300, 60]}}))
    yield dataclasses.replace(base, subject=SubjectSpec(height_m=1.6, mass_kg=55.0,
                                                        sex="female", table="winter"),
                              muscles=("vasti_r", "vasti_l"))


@pytest.mark.parametrize("spec", list(_variants()))
def test_round_trip(spec):
    assert from_json(to_json(spec)) == spec
    assert loads(dumps(spec)) == spec
    doc = json.loads(dumps(spec))
    assert doc["format"] == "fesmsk-spec" and doc["kind"] == "cycling-run"
    assert doc["fesmsk_version"] and doc["casadi_version"]


PREDICTIVE = [
    PredictiveStudy(subject=SUBJECT, duration_s=3.0),
    PredictiveStudy(subject=SUBJECT, duration_s=1.43, periodic="full", power_weight=100.0,
                    method="shooting", mode="direct", max_iter=50,
                    ergometer=CycleSpec(vehicle="none", passive="hill"),
                    muscles=("vasti_r", "vasti_l")),
]


ROWING = [
    RowingRun(subject=SUBJECT),
    RowingRun(subject=SUBJECT, duration_s=30.0,
              ergometer=RowingSpec(fes_strength=0.5, fatigue=True, fit_stretcher=True),
              controller=RowingControllerSpec(law="attractor", attractor_variant="att",
                                              attractor_gains="ramos2017",
                                              stroke_rate_spm=20.0)),
    StrokeStudy(subject=SUBJECT, duration_s=10.0),
    StrokeStudy(subject=SUBJECT, duration_s=5.0, stroke_rate_spm=20.0, seat_travel_m=0.25,
                ergometer=RowingSpec(passive="none"), arm_weight=1.0, max_iter=30),
    TuningStudy(evaluation=CyclingRun(subject=SUBJECT)),
    TuningStudy(evaluation=CyclingRun(subject=SUBJECT, controller=ControllerSpec(law="fuzzy")),
                population=4, generations=2, windows=False, seed_current=False,
                preset="qhg-fuzzy", ga_seed=3),
]


@pytest.mark.parametrize("spec", PREDICTIVE + ROWING)
def test_predictive_round_trip(spec):
    assert from_json(to_json(spec)) == spec
    assert loads(dumps(spec)) == spec
    kind = {PredictiveStudy: "predictive-study", RowingRun: "rowing-run",
            StrokeStudy: "stroke-study", TuningStudy: "tuning-study"}[type(spec)]
    assert json.loads(dumps(spec))["kind"] == kind


def test_every_registered_kind_round_trips():
    """Each registered top-level spec type has a round-trip case above or here."""
    kinds = registered()
    assert "cycling-run" in kinds
    covered = {"cycling-run", "predictive-study", "rowing-run", "stroke-study",
               "tuning-study", "seat-study", "design-study", "identification-job",
               "model-build",
               # tests/test_tool_specs.py
               "muscle-simulation", "muscle-plot", "moment-arm-table", "data-synthesis",
               "model-view", "osim-import"}
    assert set(kinds) <= covered, f"add round-trip cases for {set(kinds) - covered}"


def _doc():
    return to_json(CyclingRun(subject=SUBJECT, reference=ReferenceSpec(cadence_rpm=35.0),
                              duration_s=2.0))


def _error(doc) -> InputError:
    with pytest.raises(InputError) as ei:
        from_json(json.loads(json.dumps(doc)))
    return ei.value


def test_unknown_key_names_the_field():
    doc = _doc()
    doc["spec"]["controller"]["kp_gain"] = 0.3
    e = _error(doc)
    assert e.field == "spec.controller.kp_gain" and "not a field of ControllerSpec" in str(e)


def test_wrong_unit_key_is_unknown():
    """A duration in milliseconds under its own name is not silently ignored."""
    doc = _doc()
    doc["spec"]["duration_ms"] = doc["spec"].pop("duration_s") * 1000
    e = _error(doc)
    assert e.field == "spec.duration_ms"
    assert len(str(e).splitlines()) == 1


@pytest.mark.parametrize("path,value,needle", [
    (("controller", "kp"), "0.3", "must be a number"),
    (("controller", "kp"), 500.0, "kp"),
    (("controller", "law"), "pidd", "one of"),
    (("subject", "height_m"), 0.5, "height_m"),
    (("subject", "sex"), "m", "one of"),
    (("duration_s",), -1.0, "duration_s"),
    (("controller", "seed"), 1.5, "integer"),
    (("ergometer", "flywheel"), 1, "true or false"),
    (("disturbances",), ["wind=3"], "KIND"),
])
def test_bad_values_name_the_field(path, value, needle):
    doc = _doc()
    node = doc["spec"]
    for k in path[:-1]:
        node = node[k]
    node[path[-1]] = value
    e = _error(doc)
    assert path[-1] in e.field and needle in str(e), str(e)


def test_non_finite_refused_both_ways():
    with pytest.raises(InputError, match="non-finite"):
        loads(dumps(CyclingRun(subject=SUBJECT)).replace('"ramp_s": 0.0', '"ramp_s": NaN'))
    with pytest.raises(InputError):
        dataclasses.replace(CyclingRun(subject=SUBJECT), max_step_s=float("nan"))


@pytest.mark.parametrize("key,value", [("format_version", 99), ("format", "other"),
                                       ("kind", "nope"), ("extra", 1)])
def test_envelope_checked(key, value):
    doc = _doc()
    doc[key] = value
    e = _error(doc)
    assert key in e.field


def test_missing_required_field():
    doc = _doc()
    del doc["spec"]["subject"]
    assert _error(doc).field == "spec.subject"


def _numbers(path: Path):
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    return rows[0], [[float(x) for x in r] for r in rows[1:]]


def _close(a, b, rel=1e-9):
    return all(abs(x - y) <= rel * max(1.0, abs(x), abs(y)) for x, y in zip(a, b))


def test_simulate_rerun_reproduces(tmp_path, capsys):
    a, b = tmp_path / "a", tmp_path / "b"
    assert main(["simulate", "--height-m", "1.75", "--mass-kg", "70", "--sex", "male",
                 "--duration-s", "1.5", "--cadence-rpm", "35", "--controller", "fuzzy",
                 "--disturbance", "noise=2", "--no-progress", "--out", str(a)]) == 0
    spec = read_spec(a / "spec.json")
    assert spec.controller.law == "fuzzy" and spec.disturbances == ("noise=2",)
    assert main(["run", str(a / "spec.json"), "--out", str(b), "--no-progress"]) == 0
    ha, ra = _numbers(a / "trajectory.csv")
    hb, rb = _numbers(b / "trajectory.csv")
    assert ha == hb and len(ra) == len(rb) > 100
    assert all(_close(x, y) for x, y in zip(ra, rb))
    sa = json.loads((a / "summary.json").read_text())
    sb = json.loads((b / "summary.json").read_text())
    assert sa == sb
    assert (b / "spec.json").read_text() == (a / "spec.json").read_text()
    manifest = json.loads((b / "fesmsk-output.json").read_text())
    assert manifest["command"] == "simulate" and "spec.json" in manifest["files"]


def test_simulate_spec_records_the_gains_it_used(tmp_path):
    """spec.json of `simulate --controller pi` names the gains, sample time and braking gain
    of the verified QHG-PI (Ramos 2017 Table 5.3: kp 0.35, ki 0.31, braking 0.59, read from
    models/controllers here) instead of leaving them unset, and rerunning it reproduces."""
    from fesmsk.params import load_yaml
    qhg = load_yaml("controllers/ramos2017_cycling.yaml")["controllers"]["qhg-pi"]
    a, b = tmp_path / "a", tmp_path / "b"
    assert main(["simulate", "--height-m", "1.75", "--mass-kg", "70", "--sex", "male",
                 "--duration-s", "1.0", "--cadence-rpm", "35", "--controller", "pi",
                 "--no-progress", "--out", str(a)]) == 0
    c = read_spec(a / "spec.json").controller
    assert (c.kp, c.ki, c.braking_gain) == (qhg["kp"], qhg["ki"], qhg["braking_gain"])
    assert c.ts_s == pytest.approx(0.02)
    assert main(["run", str(a / "spec.json"), "--out", str(b), "--no-progress"]) == 0
    assert _numbers(a / "trajectory.csv") == _numbers(b / "trajectory.csv")
    assert (b / "spec.json").read_text() == (a / "spec.json").read_text()


def test_edited_spec_is_a_variant(tmp_path):
    """Editing one field of spec.json and running it changes exactly that."""
    a, b = tmp_path / "a", tmp_path / "b"
    assert main(["simulate", "--height-m", "1.75", "--mass-kg", "70", "--sex", "male",
                 "--duration-s", "1.0", "--cadence-rpm", "35", "--no-progress",
                 "--out", str(a)]) == 0
    doc = json.loads((a / "spec.json").read_text())
    doc["spec"]["reference"]["cadence_rpm"] = 30.0
    edited = tmp_path / "edited.json"
    edited.write_text(json.dumps(doc))
    assert main(["run", str(edited), "--out", str(b), "--no-progress"]) == 0
    sb = json.loads((b / "summary.json").read_text())
    assert read_spec(b / "spec.json").reference.cadence_rpm == 30.0
    assert sb["reference"] != json.loads((a / "summary.json").read_text())["reference"]


def test_run_bad_spec_one_line(tmp_path, capsys):
    doc = _doc()
    doc["spec"]["controller"]["kp"] = "high"
    f = tmp_path / "s.json"
    f.write_text(json.dumps(doc))
    assert main(["run", str(f), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "spec.controller.kp" in err[0] and str(f) in err[0]
    assert not (tmp_path / "o").exists()


TIMING_KEYS = {"build_s", "wall_s", "guess_s", "solve_s", "elapsed_s", "formulation_s"}


def _without_timings(x):
    if isinstance(x, dict):
        return {k: _without_timings(v) for k, v in x.items() if k not in TIMING_KEYS}
    if isinstance(x, list):
        return [_without_timings(v) for v in x]
    return x


def test_optimise_rerun_reproduces(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    assert main(["optimise", "--height-m", "1.75", "--mass-kg", "70", "--sex", "male",
                 "--duration-s", "0.5", "--cadence-rad-s", "4.4", "--no-progress",
                 "--out", str(a)]) == 0
    spec = read_spec(a / "spec.json")
    assert isinstance(spec, PredictiveStudy) and spec.duration_s == 0.5
    assert main(["run", str(a / "spec.json"), "--out", str(b), "--no-progress"]) == 0
    for table in ("controls.csv", "trajectory.csv"):
        ha, ra = _numbers(a / table)
        hb, rb = _numbers(b / table)
        assert ha == hb and len(ra) == len(rb) > 10
        assert all(_close(x, y) for x, y in zip(ra, rb)), table
    sa = json.loads((a / "summary.json").read_text())
    sb = json.loads((b / "summary.json").read_text())
    assert sa["ipopt_status" if "ipopt_status" in sa else "status"] == \
        sb["ipopt_status" if "ipopt_status" in sb else "status"]
    assert _without_timings(sa) == _without_timings(sb)


ROW = ["--ergometer", "rowing", "--height-m", "1.80", "--mass-kg", "75", "--sex", "male"]


def test_rowing_simulate_rerun_reproduces(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    assert main(["simulate", *ROW, "--controller", "pd", "--activation", "0.6",
                 "--duration-s", "2", "--no-progress", "--out", str(a)]) == 0
    spec = read_spec(a / "spec.json")
    assert isinstance(spec, RowingRun) and spec.controller.law == "pd"
    assert main(["run", str(a / "spec.json"), "--out", str(b), "--no-progress"]) == 0
    ha, ra = _numbers_mixed(a / "trajectory.csv")
    hb, rb = _numbers_mixed(b / "trajectory.csv")
    assert ha == hb and ra == rb and len(ra) > 100
    assert json.loads((a / "summary.json").read_text()) == \
        json.loads((b / "summary.json").read_text())


def test_stroke_rerun_reproduces(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    assert main(["optimise", *ROW, "--stroke-rate-spm", "24", "--seat-travel-m", "0.30",
                 "--duration-s", "2.5", "--no-progress", "--out", str(a)]) == 0
    assert isinstance(read_spec(a / "spec.json"), StrokeStudy)
    assert main(["run", str(a / "spec.json"), "--out", str(b), "--no-progress"]) == 0
    ha, ra = _numbers_mixed(a / "trajectory.csv")
    hb, rb = _numbers_mixed(b / "trajectory.csv")
    assert ha == hb and len(ra) == len(rb) > 50
    for x, y in zip(ra, rb):
        assert all(u == v if isinstance(u, str) else abs(u - v) <= 1e-9 * max(1.0, abs(u))
                   for u, v in zip(x, y))
    sa = json.loads((a / "summary.json").read_text())
    sb = json.loads((b / "summary.json").read_text())
    assert sa["ipopt_status"] == sb["ipopt_status"] == "Solve_Succeeded"
    assert _without_timings(sa) == _without_timings(sb)


def _numbers_mixed(path):
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))

    def num(x):
        try:
            return float(x)
        except ValueError:
            return x
    return rows[0], [[num(x) for x in r] for r in rows[1:]]


def test_attractor_default_rows(tmp_path):
    """Good defaults: the family name alone gives the verified variant (att_osc, fesmsk's
    re-tuned gains): >= 20 strokes/min without a stall over 30 s (docs/rowing.md; Ramos's
    printed Table 6.3 rows 13.4 (ATT) or stalls (ATT+OSC) on this plant)."""
    out = tmp_path / "att"
    assert main(["simulate", *ROW, "--controller", "attractor", "--duration-s", "30",
                 "--no-progress", "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["attractor_gains"] == "fesmsk"
    assert read_spec(out / "spec.json").controller.attractor_variant == "att_osc"
    m = s["metrics"]
    assert m["strokes_per_min"] >= 20.0 and m["stalls"] == 0, m


@pytest.mark.parametrize("argv,flag", [
    (["simulate", *ROW, "--cadence-rpm", "30", "--duration-s", "1"], "--cadence-rpm"),
    (["simulate", *ROW, "--controller-preset", "qhg-pi"], "--controller-preset"),
    (["optimise", *ROW, "--duration-s", "5", "--cadence-rad-s", "3"], "--cadence-rad-s"),
    (["simulate", "--height-m", "1.8", "--mass-kg", "75", "--sex", "male", "--duration-s", "1",
      "--cadence-rpm", "30", "--activation", "0.5"], "--activation"),
    (["optimise", "--height-m", "1.8", "--mass-kg", "75", "--sex", "male", "--duration-s", "1",
      "--seat-travel-m", "0.3"], "--seat-travel-m"),
])
def test_other_ergometer_flags_refused(tmp_path, capsys, argv, flag):
    assert main([*argv, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"error: {flag} = ") and "applies to" in err[0]
    assert not (tmp_path / "o").exists()


def test_tune_rerun_reproduces(tmp_path):
    """The GA is seeded: a rerun of tune's spec.json finds the same best controller, the same
    history and the same evaluated vectors (wall times aside)."""
    a, b = tmp_path / "a", tmp_path / "b"
    assert main(["tune", "--height-m", "1.80", "--mass-kg", "75", "--sex", "male",
                 "--controller", "pi", "--reference-profile", "constant", "--cadence-rpm", "35",
                 "--duration-s", "1.5", "--population", "3", "--generations", "2",
                 "--workers", "0", "--no-progress", "--out", str(a)]) == 0
    spec = read_spec(a / "spec.json")
    assert isinstance(spec, TuningStudy) and spec.population == 3
    assert spec.evaluation.duration_s == 1.5
    assert main(["run", str(a / "spec.json"), "--out", str(b), "--workers", "0",
                 "--no-progress"]) == 0
    assert (a / "best.yaml").read_text() == (b / "best.yaml").read_text()
    assert (a / "history.csv").read_text() == (b / "history.csv").read_text()
    ea, eb = (list(csv.DictReader(open(p / "evaluations.csv"))) for p in (a, b))
    assert [{k: v for k, v in r.items() if k != "wall_s"} for r in ea] == \
        [{k: v for k, v in r.items() if k != "wall_s"} for r in eb]
    best = read_spec(a / "best" / "spec.json")
    assert best.controller.tuned["controller"] == "pi"


def test_seat_study_round_trip_and_rerun(tmp_path):
    """The seat study's resolved subjects (NaN 'not given' fields as null) round-trip, and
    `fesmsk run` reproduces its tables byte for byte."""
    from fesmsk.studies.specs import SeatStudy
    a, b = tmp_path / "a", tmp_path / "b"
    assert main(["seat-study", "--height-m", "1.70", "--mass-kg", "65", "--sex", "female",
                 "--l-cr-cm", "15", "20", "--no-figures", "--quiet", "--out", str(a)]) == 0
    spec = read_spec(a / "spec.json")
    assert isinstance(spec, SeatStudy) and from_json(to_json(spec)) == spec
    assert math.isnan(spec.subjects[0].age_years)             # "not given", written as null
    assert json.loads((a / "spec.json").read_text())["spec"]["subjects"][0]["age_years"] is None
    assert main(["run", str(a / "spec.json"), "--out", str(b)]) == 0
    for table in ("optimum.csv", "intervals.csv", "refined.csv", "postures.csv"):
        assert (a / table).read_bytes() == (b / table).read_bytes(), table


def test_design_study_rerun_reproduces(tmp_path):
    from fesmsk.studies.specs import DesignStudy
    a, b = tmp_path / "a", tmp_path / "b"
    assert main(["design-study", "--study", "nsga2", "--population", "4", "--generations", "1",
                 "--duration-s", "2", "--workers", "0", "--no-progress", "--out", str(a)]) == 0
    spec = read_spec(a / "spec.json")
    assert isinstance(spec, DesignStudy) and from_json(to_json(spec)) == spec
    assert main(["run", str(a / "spec.json"), "--out", str(b), "--workers", "0",
                 "--no-progress"]) == 0
    assert (a / "pareto.csv").read_bytes() == (b / "pareto.csv").read_bytes()


def test_identify_rerun_reproduces(tmp_path):
    """identify writes OUT/spec.json; running it identifies the same data again with the
    same options: the same estimates (IPOPT is deterministic), to 1e-9 relative."""
    from fesmsk.studies.specs import IdentificationJob
    data, a, b = tmp_path / "data", tmp_path / "a", tmp_path / "b"
    assert main(["data", "synth", "--subjects", "1", "--seed", "3", "--out", str(data)]) == 0
    assert main(["identify", str(data), "--out", str(a), "--workers", "0", "--no-plot",
                 "--no-delay", "--no-drift", "--no-progress", "--hessian", "gauss-newton",
                 "--codegen", "off"]) == 0
    job = read_spec(a / "spec.json")
    assert isinstance(job, IdentificationJob) and job.delay is False and job.plot is False
    # solver options are fields of the job, and reach the fit (its provenance records them)
    assert (job.hessian, job.codegen) == ("gauss-newton", "off")
    opts = json.loads((a / "S001" / "params.json").read_text())["provenance"]["options"]
    assert (opts["hessian"], opts["codegen"]) == ("gauss-newton", "off")
    assert from_json(to_json(job)) == job
    assert main(["run", str(a / "spec.json"), "--out", str(b), "--workers", "0",
                 "--no-progress"]) == 0
    pa = json.loads((a / "S001" / "params.json").read_text())
    pb = json.loads((b / "S001" / "params.json").read_text())
    for m in pa["muscles"]:
        for k in ("tau1_s", "tau2_s", "km"):
            x, y = (p["muscles"][m]["parameters"][k]["estimate"] for p in (pa, pb))
            assert abs(x - y) <= 1e-9 * abs(x), (m, k)
        assert pa["muscles"][m]["a_theta"]["poly_N_per_s"] == \
            pytest.approx(pb["muscles"][m]["a_theta"]["poly_N_per_s"], rel=1e-9)


@pytest.mark.parametrize("argv", [
    ["--ergometer", "cycle", "--seat-x-m", "0.65", "--seat-y-m", "0.05", "--trunk-rad", "1.2"],
    ["--ergometer", "rowing", "--thigh-m", "0.45"],
])
def test_model_build_rerun_reproduces(tmp_path, argv):
    from fesmsk.studies.specs import ModelBuild
    a, b = tmp_path / "a", tmp_path / "b"
    assert main(["model", "build", "--height-m", "1.75", "--mass-kg", "70", "--sex", "male",
                 *argv, "--out", str(a)]) == 0
    spec = read_spec(a / "spec.json")
    assert isinstance(spec, ModelBuild) and from_json(to_json(spec)) == spec
    assert main(["run", str(a / "spec.json"), "--out", str(b)]) == 0
    for f in ("subject.urdf", "model.json"):
        assert (a / f).read_bytes() == (b / f).read_bytes(), f
