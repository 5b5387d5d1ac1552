"""Fuzzing the command line and its input files (issue "No data lost", item 6).

Property, for every generated case: the command exits 0 with its result, or exits 2 with one
``error:`` line (warnings aside) that names the field - never a traceback, never a hang
(each case has a time budget), never a changed input file. The expected value is the
contract itself; the inputs' bytes are compared (SHA-256) before and after every case.

Generated: one flag of a command replaced by a hostile value (NaN, ±inf, negatives, huge,
text, empty, hexadecimal, exponent overflow), and the input files of fesmsk (subject.json,
params.json, a --gains YAML, a seat-study subjects YAML, a pulse-width CSV, a result's
trajectory.csv, a spec.json) with keys deleted or added, values replaced by wrong types,
NaN/inf or out-of-range numbers, and the text truncated at any point.

Profiles (``FESMSK_FUZZ``): ``ci`` (default: derandomised, the same cases every run, 20 per
cheap test and 5 where a valid case runs a simulation) and ``long`` (``FESMSK_FUZZ=long
python -m pytest tests/test_fuzz.py -n 0 -s``: 80 / 30 per test, 700+ cases). Each test
prints how many cases it ran.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import math
import os
import shutil
import signal
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fesmsk._paths import model_file
from fesmsk.cli import main

PROFILE = os.environ.get("FESMSK_FUZZ", "ci")
#: examples per test: (cheap cases, cases that may run a simulation) per profile
EXAMPLES = {"ci": (20, 5), "long": (80, 30)}[PROFILE]


def fuzz(expensive: bool = False):
    """The profile's settings: ``ci`` is derandomised (the same cases every run)."""
    return settings(derandomize=PROFILE == "ci", deadline=None, database=None,
                    max_examples=EXAMPLES[1 if expensive else 0],
                    suppress_health_check=list(HealthCheck))
CASE_BUDGET_S = 60          # a case that runs longer is a hang
COUNTS: dict[str, int] = {}


class CaseTimeout(Exception):
    pass


def _alarm(_sig, _frame):
    raise CaseTimeout("case exceeded its time budget")


def digest(paths) -> dict:
    out = {}
    for p in paths:
        p = Path(p)
        files = [p] if p.is_file() else sorted(q for q in p.rglob("*") if q.is_file())
        for f in files:
            out[str(f)] = hashlib.sha256(f.read_bytes()).hexdigest()
    return out


def check_case(argv, inputs, name: str):
    """Run ``fesmsk argv`` in process and assert the contract (module docstring)."""
    COUNTS[name] = COUNTS.get(name, 0) + 1
    before = digest(inputs)
    err, out = io.StringIO(), io.StringIO()
    old = signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(CASE_BUDGET_S)
    try:
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
            rc = main([str(a) for a in argv])
    except CaseTimeout:
        pytest.fail(f"hang: {argv}")
    except BaseException as exc:   # noqa: BLE001 - a traceback is the failure being sought
        pytest.fail(f"{type(exc).__name__}: {exc} for {argv}")
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)
    text = err.getvalue()
    assert "Traceback" not in text, (argv, text)
    assert rc in (0, 2), (rc, argv, text)
    if rc == 2:
        lines = [ln for ln in text.splitlines() if ln.strip()
                 and not ln.lstrip().startswith("warning") and "%|" not in ln]
        assert len(lines) == 1 and lines[0].startswith("error: "), (argv, text)
        assert len(lines[0]) > len("error: ") + 5, (argv, text)
    assert digest(inputs) == before, f"an input changed: {argv}"
    return rc


HOSTILE = st.one_of(
    st.sampled_from(["nan", "NaN", "inf", "-inf", "", " ", "-", "1e400", "-1e400", "0x10",
                     "1,5", "true", "None", "0", "-1", "1e-320", "99999999", "1" * 40,
                     "\u00e9", "--", "3.", ".5", "+2"]),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(min_value=-10 ** 12, max_value=10 ** 12).map(str),
    st.text(max_size=6))

SUBJ = ["--height-m", "1.75", "--mass-kg", "70", "--sex", "male"]
#: command -> (base argv, flags to fuzz, may run a simulation)
FLAG_CASES = {
    "model build": (["model", "build", *SUBJ, "--ergometer", "cycle"],
                    ["--height-m", "--mass-kg", "--seat-x-m", "--seat-y-m", "--crank-length-m",
                     "--trunk-rad", "--knee-limit-deg", "--thigh-m", "--sex", "--table",
                     "--ergometer"], False),
    "muscle simulate": (["muscle", "simulate", "--model", "ding2007", "--frequency-hz", "33",
                         "--pulse-width-us", "300", "--duration-s", "0.2"],
                        ["--frequency-hz", "--pulse-width-us", "--duration-s", "--sample-s",
                         "--model"], False),
    "seat-study": (["seat-study", "--height-m", "1.7", "--mass-kg", "65", "--sex", "female",
                    "--l-cr-cm", "15", "15", "--q-tr-rad", "1", "1", "--quiet",
                    "--no-figures", "--no-refine", "--no-sensitivity"],
                   ["--height-m", "--mass-kg", "--sex", "--age-years", "--cadence-rpm",
                    "--seat-step-cm", "--knee-limit-deg", "--crank-samples", "--thigh-cm",
                    "--leg-cm"], False),
    "simulate": (["simulate", *SUBJ, "--duration-s", "0.05", "--cadence-rpm", "35",
                  "--no-progress"],
                 ["--duration-s", "--cadence-rpm", "--kp", "--ki", "--delay-s",
                  "--frequency-hz", "--max-pulse-width-us", "--ts-s", "--seat-x-m",
                  "--controller", "--disturbance", "--fes-strength", "--max-step-s",
                  "--initial-cadence-rpm", "--intensity", "--braking-gain"], True),
}


def _replace(argv, flag, value):
    argv = list(argv)
    if flag in argv:
        argv[argv.index(flag) + 1] = value
    else:
        argv += [flag, value]
    return argv


@pytest.mark.parametrize("command", list(FLAG_CASES))
def test_fuzz_flags(tmp_path_factory, command):
    base, flags, expensive = FLAG_CASES[command]

    @fuzz(expensive)
    @given(flag=st.sampled_from(flags), value=HOSTILE)
    def case(flag, value):
        d = tmp_path_factory.mktemp("f")
        out = d / ("o.csv" if command == "muscle simulate" else "o")
        check_case(_replace(base, flag, value) + ["--out", out], [], command)

    case()
    print(f"{command}: {COUNTS.get(command, 0)} cases")


# ------------------------------------------------------------------------- input files

def _mutations(doc):
    """A strategy of edited copies of a JSON-like document: a key removed, added, a value
    replaced (wrong type, NaN, inf, negative, huge), nested anywhere."""
    paths = []

    def walk(x, path):
        if isinstance(x, dict):
            for k, v in x.items():
                paths.append(path + (k,))
                walk(v, path + (k,))
        elif isinstance(x, list):
            for i, v in enumerate(x[:3]):
                paths.append(path + (i,))
                walk(v, path + (i,))
    walk(doc, ())
    values = st.one_of(st.sampled_from([None, "x", -1, 0, 1e12, -1e12, [], {}, True,
                                        math.nan, math.inf, -math.inf, "", [1, 2]]),
                       st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=4))

    @st.composite
    def mutated(draw):
        d = json.loads(json.dumps(doc))
        path = draw(st.sampled_from(paths))
        node = d
        for k in path[:-1]:
            node = node[k]
        op = draw(st.sampled_from(["replace", "delete", "add"]))
        key = path[-1]
        if op == "delete" and isinstance(node, dict):
            del node[key]
        elif op == "add" and isinstance(node, dict):
            node[draw(st.text(min_size=1, max_size=6))] = draw(values)
        else:
            node[key] = draw(values)
        return d
    return mutated()


def _text_variants(text: str):
    """The text itself truncated anywhere, or one character replaced."""
    return st.one_of(
        st.integers(0, max(len(text) - 1, 0)).map(lambda i: text[:i]),
        st.tuples(st.integers(0, max(len(text) - 1, 0)), st.sampled_from(list(",:{}[]\"\n0x-")))
        .map(lambda t: text[:t[0]] + t[1] + text[t[0] + 1:]))


def _dump(doc, kind):
    if kind == "json":
        return json.dumps(doc, allow_nan=True)
    return yaml.safe_dump(doc)


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    """Shared inputs: example subject S001, a quick cycling result, its spec.json."""
    d = tmp_path_factory.mktemp("fuzz")
    shutil.copytree(model_file("example_data", "S001"), d / "S001")
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        assert main(["simulate", *SUBJ, "--duration-s", "0.3", "--cadence-rpm", "35",
                     "--no-progress", "--out", str(d / "sim")]) == 0
        assert main(["model", "build", *SUBJ, "--ergometer", "cycle", "--out",
                     str(d / "model")]) == 0
    return d


def _file_case(tmp_path_factory, name, write, argv_of, inputs_of):
    d = tmp_path_factory.mktemp("c")
    path = write(d)
    check_case(argv_of(path, d), inputs_of(path), name)


def test_fuzz_subject_json(tmp_path_factory, workdir):
    meta = json.loads((workdir / "S001" / "subject.json").read_text())
    text = (workdir / "S001" / "subject.json").read_text()

    @fuzz()
    @given(content=st.one_of(_mutations(meta).map(lambda m: _dump(m, "json")),
                             _text_variants(text)))
    def case(content):
        def write(d):
            shutil.copytree(workdir / "S001", d / "S001")
            (d / "S001" / "subject.json").write_text(content)
            return d / "S001"
        _file_case(tmp_path_factory, "subject.json", write,
                   lambda p, d: ["data", "validate", p], lambda p: [p])
    case()
    print(f"subject.json: {COUNTS.get('subject.json', 0)} cases")


def test_fuzz_gains_yaml(tmp_path_factory, workdir):
    gains = {"controller": "pi", "kp": 0.4, "ki": 0.3, "braking_gain": 0.5,
             "windows_deg": {"quadriceps": [300.0, 40.0], "hamstrings": [60.0, 230.0]}}
    text = yaml.safe_dump(gains)

    @fuzz(expensive=True)
    @given(content=st.one_of(_mutations(gains).map(lambda m: _dump(m, "yaml")),
                             _text_variants(text)))
    def case(content):
        def write(d):
            (d / "gains.yaml").write_text(content)
            return d / "gains.yaml"
        _file_case(tmp_path_factory, "gains.yaml", write,
                   lambda p, d: ["simulate", *SUBJ, "--duration-s", "0.05", "--cadence-rpm",
                                 "35", "--no-progress", "--gains", p, "--out", d / "o"],
                   lambda p: [p])
    case()
    print(f"gains.yaml: {COUNTS.get('gains.yaml', 0)} cases")


def test_fuzz_subjects_yaml(tmp_path_factory):
    doc = yaml.safe_load(model_file("subjects", "jafari2022.yaml").read_text())
    doc["subjects"] = {"S1": doc["subjects"]["S1"]}
    text = yaml.safe_dump(doc)

    @fuzz()
    @given(content=st.one_of(_mutations(doc).map(lambda m: _dump(m, "yaml")),
                             _text_variants(text)))
    def case(content):
        def write(d):
            (d / "in").mkdir()
            (d / "in" / "subjects.yaml").write_text(content)
            return d / "in" / "subjects.yaml"
        _file_case(tmp_path_factory, "subjects.yaml", write,
                   lambda p, d: ["seat-study", "--subjects", p, "--l-cr-cm", "15", "15",
                                 "--q-tr-rad", "1", "1", "--quiet", "--no-figures",
                                 "--no-refine", "--no-sensitivity", "--out", d / "o"],
                   lambda p: [p])
    case()
    print(f"subjects.yaml: {COUNTS.get('subjects.yaml', 0)} cases")


def test_fuzz_pulse_width_csv(tmp_path_factory):
    text = "time_s,pulse_width_us\n0,300\n0.1,400\n0.15,250\n"

    @fuzz()
    @given(content=_text_variants(text))
    def case(content):
        def write(d):
            (d / "pw.csv").write_text(content)
            return d / "pw.csv"
        _file_case(tmp_path_factory, "pulse-width csv", write,
                   lambda p, d: ["muscle", "simulate", "--model", "ding2007", "--frequency-hz",
                                 "33", "--duration-s", "0.2", "--pulse-width-file", p, "--out",
                                 d / "f.csv"], lambda p: [p])
    case()
    print(f"pulse-width csv: {COUNTS.get('pulse-width csv', 0)} cases")


def test_fuzz_trajectory_csv(tmp_path_factory, workdir):
    text = (workdir / "sim" / "trajectory.csv").read_text()
    head = "\n".join(text.splitlines()[:40]) + "\n"

    @fuzz()
    @given(content=_text_variants(head))
    def case(content):
        def write(d):
            shutil.copytree(workdir / "sim", d / "sim")
            (d / "sim" / "trajectory.csv").write_text(content)
            return d / "sim"
        _file_case(tmp_path_factory, "trajectory.csv", write,
                   lambda p, d: ["view", p, "--html", d / "v.html"], lambda p: [p])
    case()
    print(f"trajectory.csv: {COUNTS.get('trajectory.csv', 0)} cases")


def test_fuzz_spec_json(tmp_path_factory, workdir):
    model_spec = json.loads((workdir / "model" / "spec.json").read_text())
    text = (workdir / "model" / "spec.json").read_text()

    @fuzz()
    @given(content=st.one_of(_mutations(model_spec).map(lambda m: _dump(m, "json")),
                             _text_variants(text)))
    def case(content):
        def write(d):
            (d / "spec.json").write_text(content)
            return d / "spec.json"
        _file_case(tmp_path_factory, "spec.json", write,
                   lambda p, d: ["run", p, "--out", d / "o", "--no-progress"], lambda p: [p])
    case()
    print(f"spec.json: {COUNTS.get('spec.json', 0)} cases")


def test_fuzz_params_json(tmp_path_factory, identified):
    doc = json.loads(identified[1].read_text())
    doc.pop("fit", None)            # keep the document small: the checked blocks remain

    @fuzz(expensive=True)
    @given(content=_mutations(doc).map(lambda m: _dump(m, "json")))
    def case(content):
        def write(d):
            (d / "in").mkdir()
            (d / "in" / "params.json").write_text(content)
            return d / "in" / "params.json"
        _file_case(tmp_path_factory, "params.json", write,
                   lambda p, d: ["simulate", "--params", p, "--duration-s", "0.05",
                                 "--cadence-rpm", "30", "--no-progress", "--out", d / "o"],
                   lambda p: [p])
    case()
    print(f"params.json: {COUNTS.get('params.json', 0)} cases")
