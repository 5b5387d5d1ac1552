"""Shared pytest configuration: headless plotting, fixed seeds."""

import os

import matplotlib

matplotlib.use("Agg")
os.environ.setdefault("MPLBACKEND", "Agg")
# the suite checks numerics, not speed: solves run on CasADi's VM unless a test asks for
# compiled derivatives (the default codegen "auto" reads this; tests/test_codegen.py sets
# "on" explicitly). benchmarks/ measure the default configuration.
os.environ.setdefault("FESMSK_CODEGEN", "off")

import pytest  # noqa: E402


@pytest.fixture(scope="session")
def identified(tmp_path_factory):
    """(data folder, params.json) of S001 of the shipped example data identified afresh
    (fesmsk identify's task), shared by the plant and chain tests."""
    from fesmsk._paths import model_file
    from fesmsk.ocp.identification.batch import identify_one

    out = tmp_path_factory.mktemp("ident")
    src = model_file("example_data", "S001")
    row = identify_one(str(src), str(out), plot=False)
    assert row["status"] == "ok", row["error"]
    return src, out / "S001" / "params.json"


#: test files with the longest total run time, heaviest first (the fresh-clone run's
#: --durations, 2026-12-24). With ``--dist loadfile --no-loadscope-reorder`` (pyproject's
#: addopts) xdist hands out whole files in collection order (its default reorders them by
#: their number of tests); starting the long ones first keeps one worker from finishing a
#: 2-min file alone at the end (longest-processing-time-first scheduling). Order-independent
#: tests only change when they run.
HEAVY_FIRST = ("test_population.py", "test_readme_commands.py", "test_specs.py",
               "test_rowing_ocp.py", "test_identify_lifecycle.py",
               "test_identification_recovery.py", "test_identification_quality.py",
               "test_uncertainty.py", "test_control_chain.py", "test_batch_identification.py")


def pytest_collection_modifyitems(session, config, items):
    rank = {name: i for i, name in enumerate(HEAVY_FIRST)}
    items.sort(key=lambda it: rank.get(it.path.name, len(HEAVY_FIRST)))   # stable
