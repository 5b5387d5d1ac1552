"""The tool commands as specs (fesmsk.studies.tool_specs): ``muscle simulate | plot |
moment-arms``, ``data synth``, ``view --html`` and ``model import-osim`` each write their
spec.json (a one-file result: ``F.spec.json`` beside it), and ``fesmsk run`` of it reproduces
the result.

Expected values: a round trip returns an equal spec; a rerun reproduces the first run's files
byte for byte (every computation here is deterministic: the Ding/Riener integrators, the
seeded generator, the path geometry, the XML reader); the force-response values themselves are
checked against the library in tests/test_activation_cli.py.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from fesmsk.cli import main
from fesmsk.errors import InputError
from fesmsk.io.specs import dumps, from_json, loads, read_spec, to_json
from fesmsk.studies.specs import (DataSynthesis, ModelView, MomentArmTable, MusclePlot,
                                  MuscleSimulation, OsimImport)

OSIM = Path(__file__).parent / "data" / "gait10dof18musc.osim"

SPECS = [
    MuscleSimulation(model="ding2007", frequency_hz=33.0, duration_s=1.0,
                     pulse_widths_us=((0.0, 400.0), (0.5, 250.0))),
    MuscleSimulation(model="ding2003-fatigue", frequency_hz=20.0, duration_s=2.0,
                     sample_s=0.01),
    MusclePlot(), MusclePlot(moment_arms=True, height_m=1.62, mass_kg=58.0, sex="female",
                             table="winter"),
    MomentArmTable(height_m=1.75, mass_kg=70.0, sex="male", side="l"),
    DataSynthesis(subjects=2, seed=5, protocol="coelho2025+frequency"),
    ModelView(source="results/model", animate=True, frames=12),
    OsimImport(file="x.osim", name="imported", sex="female"),
]


@pytest.mark.parametrize("spec", SPECS, ids=lambda s: type(s).__name__)
def test_round_trip(spec):
    assert from_json(to_json(spec)) == spec
    assert loads(dumps(spec)) == spec


@pytest.mark.parametrize("edit,field", [
    (lambda d: d.update(frequency_hz=500.0), "spec.frequency_hz"),
    (lambda d: d.update(pulse_widths_us=[[0.0, 400.0], [0.0, 300.0]]),
     "spec.pulse_widths_us[1]"),
    (lambda d: d.update(pulse_widths_us=[[0.1, 400.0]]), "spec.pulse_widths_us[0].time_s"),
    (lambda d: d.update(pulse_widths_us=[[0.0, 4000.0]]),
     "spec.pulse_widths_us[0].pulse_width_us"),
    (lambda d: d.update(model="ding2003"), "spec.pulse_widths_us"),
    (lambda d: d.update(force_n=1.0), "spec.force_n"),
])
def test_bad_muscle_simulation_names_the_field(edit, field):
    doc = json.loads(json.dumps(to_json(SPECS[0])))
    edit(doc["spec"])
    with pytest.raises(InputError) as ei:
        from_json(doc)
    assert ei.value.field.startswith(field), ei.value.field
    assert len(str(ei.value).splitlines()) == 1


def _same_files(a: Path, b: Path, names):
    for n in names:
        assert (a / n).read_bytes() == (b / n).read_bytes(), n


def test_muscle_simulate_and_moment_arms_rerun(tmp_path):
    """One-file commands: F.csv + F.spec.json; `fesmsk run F.spec.json --out D` writes the
    same table into D (force.csv / moment_arms.csv) with spec.json."""
    sched = tmp_path / "schedule.csv"
    sched.write_text("time_s,pulse_width_us\n0,400\n0.4,250\n")
    f = tmp_path / "force.csv"
    assert main(["muscle", "simulate", "--model", "ding2007", "--frequency-hz", "33",
                 "--pulse-width-file", str(sched), "--duration-s", "0.8", "--out", str(f)]) == 0
    spec = read_spec(tmp_path / "force.spec.json")
    assert spec.pulse_widths_us == ((0.0, 400.0), (0.4, 250.0))     # the file, embedded
    sched.unlink()                                                  # not needed to rerun
    assert main(["run", str(tmp_path / "force.spec.json"), "--out", str(tmp_path / "r")]) == 0
    assert (tmp_path / "r" / "force.csv").read_bytes() == f.read_bytes()
    m = tmp_path / "ma.csv"
    assert main(["muscle", "moment-arms", "--height-m", "1.75", "--mass-kg", "70", "--sex",
                 "male", "--out", str(m)]) == 0
    assert read_spec(tmp_path / "ma.spec.json") == MomentArmTable(1.75, 70.0, "male")
    assert main(["run", str(tmp_path / "ma.spec.json"), "--out", str(tmp_path / "r2")]) == 0
    assert (tmp_path / "r2" / "moment_arms.csv").read_bytes() == m.read_bytes()


def test_muscle_plot_and_data_synth_rerun(tmp_path):
    a, b = tmp_path / "plots", tmp_path / "plots2"
    assert main(["muscle", "plot", "--out", str(a)]) == 0
    assert read_spec(a / "spec.json") == MusclePlot()
    assert main(["run", str(a / "spec.json"), "--out", str(b)]) == 0
    pngs = sorted(p.name for p in a.glob("*.png"))
    assert pngs == ["ding_response_33hz.png", "muscle_curves.png"]
    assert sorted(p.name for p in b.glob("*.png")) == pngs
    d, d2 = tmp_path / "data", tmp_path / "data2"
    assert main(["data", "synth", "--subjects", "1", "--seed", "9", "--out", str(d)]) == 0
    assert read_spec(d / "spec.json") == DataSynthesis(subjects=1, seed=9)
    assert main(["run", str(d / "spec.json"), "--out", str(d2)]) == 0
    files = sorted(str(p.relative_to(d)) for p in d.rglob("*.*")
                   if p.name not in ("fesmsk-output.json",))
    assert "S001/torque.csv" in files and "S001/truth.json" in files
    _same_files(d, d2, files)


def test_view_and_import_rerun(tmp_path):
    built = tmp_path / "model"
    assert main(["model", "build", "--height-m", "1.75", "--mass-kg", "70", "--sex", "male",
                 "--ergometer", "cycle", "--out", str(built)]) == 0
    html = tmp_path / "snap.html"
    assert main(["view", str(built), "--html", str(html)]) == 0
    spec = read_spec(tmp_path / "snap.spec.json")
    assert spec == ModelView(source=str(built))
    assert main(["run", str(tmp_path / "snap.spec.json"), "--out", str(tmp_path / "v")]) == 0
    assert (tmp_path / "v" / "view.html").read_bytes() == html.read_bytes()
    imp, imp2 = tmp_path / "imp", tmp_path / "imp2"
    assert main(["model", "import-osim", str(OSIM), "--out", str(imp)]) == 0
    assert read_spec(imp / "spec.json") == OsimImport(file=str(OSIM))
    assert main(["run", str(imp / "spec.json"), "--out", str(imp2)]) == 0
    _same_files(imp, imp2, ("muscles.yaml", "subject.urdf", "import.json"))
