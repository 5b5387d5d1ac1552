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
