"""Regression suite of bad command-line inputs (issue 10's probe): each one ends in exit
status 2 with one line on stderr that names the argument or file and what is allowed, and
writes nothing.

The expected messages are the contract written down here (not read back from the code): the
flag or file, and the allowed range or form. "Nothing written" is checked by listing the
working folder (every case runs in its own, with its inputs made first) before and after.
"""

import json
import os
import stat
from pathlib import Path

import pytest

from fesmsk.cli import main

SUBJ = ["--height-m", "1.75", "--mass-kg", "70", "--sex", "male"]
MB = ["model", "build", *SUBJ, "--ergometer", "cycle"]
MBR = ["model", "build", *SUBJ, "--ergometer", "rowing"]
OPT = ["optimise", *SUBJ, "--duration-s", "1"]
SIM = ["simulate", *SUBJ, "--duration-s", "1", "--cadence-rpm", "35"]
SEAT = ["seat-study", "--height-m", "1.7", "--mass-kg", "65", "--sex", "female",
        "--l-cr-cm", "15", "15", "--q-tr-rad", "1", "1", "--quiet", "--no-figures"]
TUNE = ["tune", *SUBJ, "--controller", "pi", "--reference-profile", "ramos2017"]
DES = ["design-study", "--study", "sweeps"]
MSIM = ["muscle", "simulate", "--model", "ding2007", "--frequency-hz", "33",
        "--duration-s", "1"]


def _inputs(root: Path) -> None:
    """The files the cases point at (made before the 'nothing written' snapshot)."""
    (root / "afile").write_text("not a folder\n")
    (root / "ro").mkdir()
    (root / "binary.bin").write_bytes(bytes(range(256)) * 4)
    (root / "list.yaml").write_text("- 1\n- 2\n")
    (root / "tabs.yaml").write_text("a: [1, 2\n")
    tm = root / "trunc_model"
    tm.mkdir()
    (tm / "model.json").write_text('{"fesmsk_model_version": 1, "ergometer": "cyc')
    wt = root / "wrongtype_model"
    wt.mkdir()
    (wt / "model.json").write_text('[1, 2, 3]\n')
    (root / "params_list.json").write_text("[1, 2]\n")
    (root / "zero_scale.yaml").write_text("model:\n  a_scale_N_per_s: 0.0\n")
    (root / "pw.csv").write_text("time_s,pulse_width_us\n0,abc\n")
    (root / "gains_bad.yaml").write_text("kp: 0.3\nkpp: 1\n")
    os.chmod(root / "ro", stat.S_IRUSR | stat.S_IXUSR | stat.S_IRGRP | stat.S_IXGRP)


CASES = [
    # output paths, checked before any computation
    (MB + ["--out", "afile"], "--out = 'afile': exists and is not a folder"),
    (MB + ["--out", "ro"], "--out = 'ro': is a read-only folder"),
    (MB + ["--out", "ro/sub"], "cannot be written: ro is read-only"),
    (MB + ["--out", ""], "must name a folder"),
    (OPT + ["--out", "afile"], "--out = 'afile': exists and is not a folder"),
    (OPT + ["--out", "ro"], "is a read-only folder"),
    (SIM + ["--out", "afile"], "--out = 'afile': exists and is not a folder"),
    (SIM + ["--out", ""], "must name a folder"),
    (SEAT + ["--out", "afile"], "exists and is not a folder"),
    (TUNE + ["--out", "afile"], "--out = 'afile': exists and is not a folder"),
    (TUNE + ["--out", "ro"], "is a read-only folder"),
    (TUNE + ["--out", ""], "must name a folder"),
    (DES + ["--out", "afile"], "--out = 'afile': exists and is not a folder"),
    (DES + ["--out", "ro/sub"], "cannot be written: ro is read-only"),
    (DES + ["--out", ""], "must name a folder"),
    (["data", "synth", "--subjects", "1", "--seed", "1", "--out", "afile"],
     "exists and is not a folder"),
    (["identify", "models_missing", "--out", "x"], "data folder = 'models_missing'"),
    (["muscle", "plot", "--out", "afile"], "exists and is not a folder"),
    (MSIM + ["--pulse-width-us", "400", "--out", "ro"], "is a folder; give a file name"),
    (MSIM + ["--pulse-width-us", "400", "--out", ""], "must name a file"),
    (MSIM + ["--pulse-width-us", "400", "--out", "ro/f.csv"], "ro is read-only"),
    (["muscle", "moment-arms", *SUBJ, "--out", "ro"], "is a folder; give a file name"),
    (["view", "trunc_model", "--html", "ro"], "is a folder; give a file name"),
    # unreadable / wrong-type files
    (["view", "trunc_model"], "trunc_model/model.json"),
    (["view", "wrongtype_model"], "wrongtype_model/model.json"),
    (["view", "binary.bin"], "binary.bin"),
    (OPT + ["--params", "binary.bin", "--out", "o"], "--params = 'binary.bin': is not readable"),
    (OPT + ["--params", "params_list.json", "--out", "o"], "params_list.json"),
    (OPT + ["--params", "missing.json", "--out", "o"], "no such file"),
    (SIM + ["--params", "missing.json", "--out", "o"], "no such file"),
    (["seat-study", "--config", "missing.yaml", "--out", "o"], "--config = 'missing.yaml': no such file"),
    (["seat-study", "--config", "binary.bin", "--out", "o"], "--config = 'binary.bin'"),
    (["seat-study", "--config", "list.yaml", "--out", "o"], "must be a YAML mapping"),
    (["seat-study", "--config", "tabs.yaml", "--out", "o"], "is not valid YAML"),
    (["seat-study", "--subjects", "binary.bin", "--out", "o"], "binary.bin"),
    (["seat-study", "--subjects", "list.yaml", "--out", "o"], "list.yaml"),
    (["seat-study", "--subjects", "missing.yaml", "--out", "o"], "no such file"),
    (SEAT + ["--params", "missing.yaml", "--out", "o"], "no such file"),
    (MSIM + ["--pulse-width-us", "400", "--params", "binary.bin", "--out", "f.csv"],
     "binary.bin"),
    (MSIM + ["--pulse-width-us", "400", "--params", "list.yaml", "--out", "f.csv"],
     "list.yaml"),
    (MSIM + ["--pulse-width-us", "400", "--params", "zero_scale.yaml", "--out", "f.csv"],
     "a_scale_N_per_s"),
    (MSIM + ["--pulse-width-file", "binary.bin", "--out", "f.csv"], "binary.bin"),
    (MSIM + ["--pulse-width-file", "pw.csv", "--out", "f.csv"], "pulse_width_us"),
    (["data", "validate", "binary.bin"], "binary.bin"),
    # unchecked numbers
    (["view", "trunc_model", "--frames", "0"], "--frames: '0': must be an integer in [2, 2000]"),
    (["view", "trunc_model", "--frames", "100000000"], "must be an integer in [2, 2000]"),
    (["view", "trunc_model", "--seconds", "nan"], "--seconds: 'nan': must be a number"),
    (["view", "trunc_model", "--seconds", "-1"], "--seconds: '-1'"),
    (["view", "trunc_model", "--crank-angle-rad", "inf"], "--crank-angle-rad: 'inf'"),
    (SEAT + ["--n-crank", "1000000000", "--out", "o"], "--n-crank: '1000000000'"),
    (SEAT + ["--n-crank", "1", "--out", "o"], "--n-crank: '1'"),
    (SEAT + ["--seat-step-cm", "0", "--out", "o"], "--seat-step-cm: '0'"),
    (SEAT + ["--seat-step-cm", "0.001", "--l-x-cm", "10", "90", "--l-y-cm", "0", "60",
             "--out", "o"], "grid"),
    (SEAT + ["--trunk-step-rad", "nan", "--out", "o"], "--trunk-step-rad: 'nan'"),
    (SEAT + ["--workers", "100000", "--out", "o"], "--workers: '100000'"),
    (SEAT + ["--cadence-rpm", "-5", "--out", "o"], "--cadence-rpm: '-5'"),
    (["data", "synth", "--subjects", "1", "--seed", "-1", "--out", "s"],
     "--seed: '-1': must be an integer in [0, 4.29497e+09]"),
    (["data", "synth", "--subjects", "0", "--seed", "1", "--out", "s"], "--subjects: '0'"),
    (["data", "synth", "--subjects", "1000000", "--seed", "1", "--out", "s"], "--subjects"),
    (["data", "synth", "--subjects", "1", "--seed", "1", "--noise-nm", "nan", "--out", "s"],
     "--noise-nm: 'nan'"),
    (OPT + ["--max-iter", "-1", "--out", "o"], "--max-iter: '-1'"),
    (OPT + ["--duration-s", "0", "--out", "o"], "--duration-s: '0'"),
    (OPT + ["--duration-s", "1e9", "--out", "o"], "--duration-s: '1e9'"),
    (OPT + ["--power-weight", "nan", "--out", "o"], "--power-weight: 'nan'"),
    (OPT + ["--power-weight", "-1", "--out", "o"], "--power-weight: '-1'"),
    (OPT + ["--cadence-rad-s", "-4", "--out", "o"], "--cadence-rad-s: '-4'"),
    (OPT + ["--power-w", "inf", "--out", "o"], "--power-w: 'inf'"),
    (OPT + ["--frequency-hz", "0", "--out", "o"], "--frequency-hz: '0'"),
    (OPT + ["--initial-cadence-rad-s", "nan", "--out", "o"], "--initial-cadence-rad-s"),
    (SIM + ["--duration-s", "nan", "--out", "o"], "--duration-s: 'nan'"),
    (SIM + ["--duration-s", "1e7", "--out", "o"], "--duration-s: '1e7'"),
    (SIM + ["--intensity", "5", "--out", "o"], "--intensity: '5': must be a number in [0, 1]"),
    (SIM + ["--kp", "nan", "--out", "o"], "--kp: 'nan'"),
    (SIM + ["--max-step-s", "0", "--out", "o"], "--max-step-s: '0'"),
    (SIM + ["--delay-s", "-1", "--out", "o"], "--delay-s: '-1'"),
    (SIM + ["--filter-s", "-1", "--out", "o"], "--filter-s: '-1'"),
    (SIM + ["--braking-gain", "-0.5", "--out", "o"], "--braking-gain: '-0.5'"),
    (SIM + ["--frequency-hz", "1e6", "--out", "o"], "--frequency-hz: '1e6'"),
    (SIM + ["--max-pulse-width-us", "0.3", "--out", "o"], "--max-pulse-width-us: '0.3'"),
    (SIM + ["--seat-x-m", "nan", "--out", "o"], "--seat-x-m: 'nan'"),
    (SIM + ["--coulomb-nm", "-1", "--out", "o"], "--coulomb-nm: '-1'"),
    (SIM + ["--viscous-nms-per-rad", "-1", "--out", "o"], "--viscous-nms-per-rad: '-1'"),
    (SIM + ["--fes-strength", "0", "--out", "o"], "--fes-strength: '0'"),
    (SIM + ["--us-per-percent", "nan", "--out", "o"], "--us-per-percent: 'nan'"),
    (SIM + ["--ts-s", "0", "--out", "o"], "--ts-s: '0'"),
    (SIM + ["--seed", "-1", "--out", "o"], "--seed: '-1'"),
    (SIM + ["--ramp-s", "inf", "--out", "o"], "--ramp-s: 'inf'"),
    (SIM + ["--cadence-rpm", "-35", "--out", "o"], "--cadence-rpm: '-35'"),
    (TUNE + ["--mutation", "2", "--out", "o"], "--mutation: '2': must be a number in [0, 1]"),
    (TUNE + ["--population", "0", "--out", "o"], "--population: '0'"),
    (TUNE + ["--workers", "-3", "--out", "o"], "--workers: '-3'"),
    (TUNE + ["--max-step-s", "1", "--out", "o"], "--max-step-s: '1'"),
    (DES + ["--population", "1", "--out", "o"], "--population: '1'"),
    (DES + ["--duration-s", "nan", "--out", "o"], "--duration-s: 'nan'"),
    (DES + ["--height-m", "17", "--out", "o"], "--height-m: '17'"),
    (DES + ["--sex", "alien", "--out", "o"], "--sex: invalid choice: 'alien'"),
    (DES + ["--table", "foo", "--out", "o"], "--table: invalid choice: 'foo'"),
    (DES + ["--scheduler", "tls://127.0.0.1:8786", "--out", "o"],
     "a tls:// scheduler needs --scheduler-tls-ca/--cert/--key or distributed.comm.tls"),
    (["identify", "x", "--out", "o", "--scheduler", "tls://127.0.0.1:8786"],
     "a tls:// scheduler needs --scheduler-tls-ca/--cert/--key"),
    (TUNE + ["--scheduler-tls-ca", "afile", "--out", "o"],
     "apply only with --scheduler tls://HOST:PORT"),
    (DES + ["--scheduler-tls-key", "afile", "--out", "o"],
     "apply only with --scheduler tls://HOST:PORT"),
    (TUNE + ["--scheduler", "tls://127.0.0.1:8786", "--scheduler-tls-ca", "nope.pem",
             "--scheduler-tls-cert", "nope.pem", "--scheduler-tls-key", "nope.pem",
             "--out", "o"], "--scheduler-tls-ca = 'nope.pem': no such file"),
    (["identify", "x", "--out", "o", "--scheduler", "tcp://127.0.0.1:8786",
      "--scheduler-tls-ca", "afile", "--scheduler-tls-cert", "afile", "--scheduler-tls-key",
      "afile"], "TLS files need a tls:// address"),
    (["identify", "x", "--out", "o", "--scheduler", "tls://127.0.0.1:8786",
      "--scheduler-tls-ca", "afile"], "give all three"),
    (["identify", "x", "--out", "o", "--scheduler", "tls://127.0.0.1:8786",
      "--scheduler-tls-ca", "nope.pem"], "--scheduler-tls-ca = 'nope.pem': no such file"),
    (["identify", "x", "--out", "o", "--scheduler-tls-ca", "afile"],
     "apply only with --scheduler tls://HOST:PORT"),
    (["identify", "x", "--out", "o", "--workers", "-1"], "--workers: '-1'"),
    (["identify", "x", "--out", "o", "--workers", "100000"], "--workers: '100000'"),
    (["muscle", "simulate", "--model", "ding2007", "--frequency-hz", "33", "--duration-s",
      "1", "--pulse-width-us", "0.3", "--out", "f.csv"], "pulse_width_us = 0.3"),
    (MSIM + ["--pulse-width-us", "100", "--out", "f.csv"], "p_d0"),
    (MSIM + ["--pulse-width-us", "400", "--sample-s", "0", "--out", "f.csv"], "sample_s"),
    # wrong values that used to pass silently
    (SEAT + ["--age-years", "-5", "--out", "o"], "--age-years: '-5'"),
    (SEAT + ["--age-years", "nan", "--out", "o"], "--age-years: 'nan'"),
    (SEAT + ["--muscles", "vasti_r", "--out", "o"], "apply only with --muscle-model hill"),
    (SEAT + ["--out", ""], "must name a folder"),
    (MBR + ["--handle-height-m", "-5", "--out", "m"], "handle_height_m"),
    (MB + ["--knee-limit-deg", "500", "--out", "m"], "knee_extension_limit_deg = 500.0: must "
     "lie in [90, 180] deg"),
    (MB + ["--seat-x-m", "nan", "--out", "m"], "seat_x_m = nan: must be finite"),
    (MB + ["--thigh-m", "-1", "--out", "m"], "thigh"),
    # issue "No data lost": items 2 and 7
    (["view", "trunc_model", "--html", ""], "--html = '': must name a file"),
    (SIM + ["--gains", "gains_bad.yaml", "--out", "o"], "--gains gains_bad.yaml = 'kpp': "
     "unknown key"),
    (SIM + ["--gains", "tabs.yaml", "--out", "o"], "--gains = 'tabs.yaml': a readable YAML "
     "file (while parsing"),
]


@pytest.mark.parametrize("argv,message", CASES,
                         ids=[f"{i:02d}-{' '.join(a)[:60]}" for i, (a, _) in enumerate(CASES)])
def test_bad_input_gives_one_line_error_and_writes_nothing(tmp_path, monkeypatch, capsys, argv,
                                                           message):
    monkeypatch.chdir(tmp_path)
    _inputs(tmp_path)
    before = sorted(str(p.relative_to(tmp_path)) for p in tmp_path.rglob("*"))
    rc = main(argv)
    err = capsys.readouterr().err
    lines = [ln for ln in err.splitlines() if ln.strip() and "warning" not in ln.lower()]
    assert rc == 2, err
    assert len(lines) == 1, err
    assert lines[0].startswith("error: "), err
    assert message in lines[0], err
    after = sorted(str(p.relative_to(tmp_path)) for p in tmp_path.rglob("*"))
    assert after == before, set(after) ^ set(before)


def test_every_command_prints_its_help(capsys):
    """``--help`` of every sub-command exits 0 (a stray ``%`` in a help text used to make
    argparse raise TypeError for simulate and tune)."""
    from fesmsk.cli import build_parser
    sub = next(a for a in build_parser()._actions if a.dest == "command")
    names = [n.split() for n in sub.choices] + [["model", "build"], ["data", "synth"],
                                                ["muscle", "simulate"]]
    for name in names:
        assert main([*name, "--help"]) == 0, name
        assert "usage:" in capsys.readouterr().out


def test_truncated_trajectory_is_one_line_error(tmp_path):
    """view reads a result's trajectory.csv through the validated reader: a truncated last
    line is an InputError naming the file and the line, not a TypeError (issue item 3)."""
    from fesmsk.errors import InputError
    from fesmsk.viz.result_view import _read_trajectory
    p = tmp_path / "trajectory.csv"
    p.write_text("time_s,crank_rad,vasti_r_activation\n0,0,0.1\n0.01,0.02,0.2\n0.02,0.0")
    with pytest.raises(InputError, match="line 4 has fewer fields"):
        _read_trajectory(p)
    p.write_text("time_s,crank_rad\n0,zero\n")
    with pytest.raises(InputError, match="crank_rad holds a value that is not a number"):
        _read_trajectory(p)


def test_unreachable_cadence_warns(tmp_path, capsys):
    """simulate warns when the mean cadence misses the reference by more than 10 % (as
    optimise does), and the summary records it (issue item 7)."""
    out = tmp_path / "c200"
    assert main(["simulate", *SUBJ, "--duration-s", "3", "--cadence-rpm", "200",
                 "--no-progress", "--out", str(out)]) == 0
    assert "warning: target missed beyond tolerance" in capsys.readouterr().out
    t = json.loads((out / "summary.json").read_text())["targets"]
    assert t["target_met"] is False and t["windows"][0]["reference_rpm"] == pytest.approx(200.0)
