"""The attractor re-tuning pipeline (pipelines/ramos2017_rowing/retune.py).

The fitness is checked against its definition on hand-made metrics (values worked out by
hand below); a two-candidate, one-generation GA on 2 s runs checks that the pipeline writes
its files, keeps Table 6.3 as the seeded candidate and reports a best J no worse than it.
"""

import importlib.util
import json
import math
from pathlib import Path

import pytest

_path = Path(__file__).resolve().parents[1] / "pipelines" / "ramos2017_rowing" / "retune.py"
_spec = importlib.util.spec_from_file_location("rowing_retune", _path)
retune = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(retune)


def test_fitness_definition():
    m = {"strokes_per_min": 18.0, "stalls": 1,
         "mean_activation": {"quadriceps": 0.1, "hamstrings": 0.3}}
    # |18 - 24|/24 = 0.25; + 1 stall; + 0.5 (0.1 + 0.3) = 0.2
    assert retune.fitness(m) == pytest.approx(1.45)
    m["strokes_per_min"] = math.nan                   # fewer than two strokes: error 1
    assert retune.fitness(m) == pytest.approx(2.2)


def test_retune_pipeline_small(tmp_path):
    out = tmp_path / "rt"
    assert retune.main(["--variant", "att_osc", "--population", "2", "--generations", "1",
                        "--duration-s", "2", "--workers", "1", "--out", str(out)]) == 0
    s = json.loads((out / "best.json").read_text())
    assert s["evaluations"] == 2 and (out / "evaluations.csv").is_file()
    assert (out / "best.png").stat().st_size > 0
    assert s["table_6_3"]["params"]["a_c1_rad_s"] == pytest.approx(3.5)
    assert s["retuned"]["J"] <= s["table_6_3"]["J"] + 1e-9   # Table 6.3 is in the population
