"""A hand-edited params.json is not trusted (issue "No data lost", item 3): each edit the
540-case probe made is refused by the one reader (fesmsk.plants.identified.
check_identification, used by IdentifiedSubject, simulate, optimise and the seat study)
with one line naming the field; the unedited file, from a real identification of the
shipped S001, is accepted.
"""

from __future__ import annotations

import copy
import json
import math

import pytest

from fesmsk.cli import main
from fesmsk.errors import InputError
from fesmsk.plants.identified import A_THETA_MAX_N_PER_S, SUPPORTED_VERSIONS, load_identification


@pytest.fixture(scope="module")
def doc(identified):
    return json.loads(identified[1].read_text())


def test_reader_version_matches_writer():
    from fesmsk.ocp.identification.report import RESULT_VERSION
    assert RESULT_VERSION in SUPPORTED_VERSIONS and max(SUPPORTED_VERSIONS) == RESULT_VERSION


def test_real_result_accepted(identified):
    assert load_identification(identified[1])["subject_id"] == "S001"


def test_typed_view_is_the_document(identified):
    """IdentifiedSubject.muscles is params.json read once: every field equals the raw JSON
    value (read here with the json module, not the reader), and the plant's drives built from
    the typed subject, from its path and from the loaded document are the same."""
    import json
    import math

    from fesmsk.plants.identified import IdentifiedSubject, identified_muscles
    raw = json.loads(identified[1].read_text())
    ident = IdentifiedSubject.from_file(identified[1])
    for g, m in ident.muscles.items():
        rec = raw["muscles"][g]
        par, fixed = rec["parameters"], rec["fixed"]
        assert (m.tau1_s, m.tau2_s, m.km) == tuple(par[k]["estimate"]
                                                  for k in ("tau1_s", "tau2_s", "km"))
        assert m.delay_s == par.get("delay_s", {}).get("estimate", 0.0)
        assert m.a_theta_poly_N_per_s == tuple(rec["a_theta"]["poly_N_per_s"])
        assert (m.pd0_s, m.pdt_s, m.tauc_s, m.r0, m.knee_moment_arm_m) == tuple(
            fixed[k] for k in ("pd0_s", "pdt_s", "tauc_s", "r0", "knee_moment_arm_m"))
        om = rec.get("anderson", {}).get("omega1_rad_per_s", {}).get("estimate", math.nan)
        assert m.omega1_rad_per_s == om or (math.isnan(om) and math.isnan(m.omega1_rad_per_s))
        assert m.ci95["km"] == tuple(par["km"]["ci95"])
    a = identified_muscles(ident)
    assert a == identified_muscles(str(identified[1])) == identified_muscles(
        load_identification(identified[1]))
    assert [d.name for d in a] == [f"{g}_{s}" for g in raw["muscles"] for s in ("r", "l")]


def _q(d):
    return d["muscles"]["quadriceps"]


def _edit_version(d):
    d["format_version"] = 99


def _edit_failed(d):
    d["quality"]["status"] = "failed"


def _edit_no_hamstrings(d):
    del d["muscles"]["hamstrings"]


def _edit_no_subject(d):
    del d["subject"]


def _edit_knee_radians(d):
    _q(d)["a_theta"]["knee_deg"] = [math.radians(k) for k in _q(d)["a_theta"]["knee_deg"]]


def _edit_ragged(d):
    _q(d)["a_theta"]["estimate_N_per_s"] = _q(d)["a_theta"]["estimate_N_per_s"][:-1]


def _edit_negative_estimate(d):
    _q(d)["a_theta"]["estimate_N_per_s"] = [-x for x in _q(d)["a_theta"]["estimate_N_per_s"]]


def _edit_estimate_x100(d):
    _q(d)["a_theta"]["estimate_N_per_s"] = [100 * x for x in _q(d)["a_theta"]["estimate_N_per_s"]]


def _edit_a_x100(d):
    at = _q(d)["a_theta"]
    for k in ("estimate_N_per_s", "poly_N_per_s", "poly_at_knee_deg_N_per_s", "se_N_per_s"):
        at[k] = [100 * x for x in at[k]]


def _edit_negative_tau(d):
    _q(d)["parameters"]["tau1_s"]["estimate"] = -0.05


def _edit_small_subject(d):
    d["subject"]["height_m"] = 0.5


EDITS = {"format_version": _edit_version, "quality.status": _edit_failed,
         "muscles": _edit_no_hamstrings, "subject": _edit_no_subject,
         "knee_deg": _edit_knee_radians, "estimate_N_per_s": _edit_ragged,
         "estimate_N_per_s[0]": _edit_negative_estimate, "a_theta": _edit_estimate_x100,
         "a_theta.": _edit_a_x100, "tau1_s": _edit_negative_tau,
         "subject.height_m": _edit_small_subject}


@pytest.mark.parametrize("field", list(EDITS))
def test_edited_file_refused(tmp_path, doc, field):
    d = copy.deepcopy(doc)
    EDITS[field](d)
    p = tmp_path / "params.json"
    p.write_text(json.dumps(d))
    with pytest.raises(InputError) as ei:
        load_identification(p)
    assert field.rstrip(".") in ei.value.field or field in str(ei.value), str(ei.value)
    assert str(p) in ei.value.field


def test_implausible_strength_bound_is_far_above_the_real_subject(doc):
    """The plausibility bound leaves the identified subject a wide margin (>10x)."""
    peak = max(max(m["a_theta"]["estimate_N_per_s"]) for m in doc["muscles"].values())
    assert A_THETA_MAX_N_PER_S > 10 * peak


@pytest.mark.parametrize("command", [["simulate", "--duration-s", "1", "--cadence-rpm", "30"],
                                     ["optimise", "--duration-s", "0.5"]])
def test_cli_refuses_edited_params(tmp_path, doc, capsys, command):
    d = copy.deepcopy(doc)
    _edit_knee_radians(d)
    p = tmp_path / "in" / "params.json"
    p.parent.mkdir()
    p.write_text(json.dumps(d))
    rc = main([*command, "--params", str(p), "--no-progress", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and "knee_deg" in err[0], err
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("edit", [_edit_negative_tau, _edit_small_subject, _edit_a_x100])
def test_seat_study_refuses_edited_params(tmp_path, doc, capsys, edit):
    """seat-study --params reads an identification through the same checks."""
    d = copy.deepcopy(doc)
    edit(d)
    p = tmp_path / "in" / "params.json"
    p.parent.mkdir()
    p.write_text(json.dumps(d))
    rc = main(["seat-study", "--params", str(p), "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and str(p) in err[0], err
    assert not (tmp_path / "o").exists()


def test_identified_subject_typed_view(identified):
    """IdentifiedSubject.muscles is the typed view of params.json: each value equals the
    document's own number (read here independently with json), the a(theta) polynomial
    reproduces the document's poly_at_knee_deg values (numpy.polyval)."""
    import numpy as np

    from fesmsk.studies.specs import IdentifiedSubject, SubjectSpec
    ident = IdentifiedSubject.from_file(identified[1])
    raw = json.loads(identified[1].read_text())
    assert ident.subject_id == "S001" and ident.quality == raw["quality"]["status"]
    assert set(ident.muscles) == set(raw["muscles"])
    for g, m in ident.muscles.items():
        r = raw["muscles"][g]
        assert m.tau1_s == r["parameters"]["tau1_s"]["estimate"]
        assert m.km == r["parameters"]["km"]["estimate"]
        assert m.ci95["tau2_s"] == tuple(r["parameters"]["tau2_s"]["ci95"])
        assert m.channel == g
        knee = np.radians(m.a_theta_knee_deg)
        fitted = np.polyval(m.a_theta_poly_N_per_s[::-1], knee)
        assert fitted == pytest.approx(r["a_theta"]["poly_at_knee_deg_N_per_s"], rel=1e-9)
    spec = SubjectSpec(identified=ident)           # and it travels in a spec
    from fesmsk.io.specs import decode_dataclass, encode
    assert decode_dataclass(SubjectSpec, json.loads(json.dumps(encode(spec))), "s") == spec


def test_shipped_yaml_parsed_once_and_returned_as_a_copy():
    """load_yaml caches a file under models/ (parsed once per process) and returns a copy:
    a caller that edits its result does not change the next caller's."""
    from fesmsk.params import load_yaml
    a = load_yaml("controllers/ramos2017_cycling.yaml")
    a["controllers"].clear()
    b = load_yaml("controllers/ramos2017_cycling.yaml")
    assert b["controllers"] and b == load_yaml("controllers/ramos2017_cycling.yaml")
