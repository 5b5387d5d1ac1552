"""The data flow of docs/architecture.md holds in the code: a static check of every import.

``ocp/`` formulates, transcribes and solves only: it imports nothing from ``studies``,
``sim``, ``control``, ``design`` or the command line; ``sim`` and ``ocp`` never import each
other; nothing in the library imports ``fesmsk.cli`` or ``pipelines``. The expected value is
the rule itself, checked on the imports Python's own parser (``ast``) finds in each file,
function-level imports included.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[1] / "fesmsk"

RULES = {
    "ocp": ("fesmsk.studies", "fesmsk.sim", "fesmsk.control", "fesmsk.design",
            "fesmsk._commands", "fesmsk.cli"),
    "sim": ("fesmsk.ocp", "fesmsk.studies", "fesmsk.design", "fesmsk._commands", "fesmsk.cli"),
    "plants": ("fesmsk.ocp", "fesmsk.sim", "fesmsk.studies", "fesmsk.design",
               "fesmsk._commands", "fesmsk.cli"),
    "studies": ("fesmsk.cli", "fesmsk._commands"),
    "io": ("fesmsk.studies", "fesmsk.ocp", "fesmsk.sim", "fesmsk._commands", "fesmsk.cli"),
}


def imports_of(path: Path):
    tree = ast.parse(path.read_text(encoding="utf-8"))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                yield a.name, node.lineno
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            yield node.module, node.lineno


@pytest.mark.parametrize("layer", list(RULES))
def test_layer_imports(layer):
    bad = []
    for f in sorted((PKG / layer).rglob("*.py")):
        for mod, line in imports_of(f):
            if any(mod == x or mod.startswith(x + ".") for x in RULES[layer]):
                bad.append(f"{f.relative_to(PKG.parent)}:{line} imports {mod}")
    assert not bad, "\n".join(bad)


def test_no_pipelines_import():
    for f in sorted(PKG.rglob("*.py")):
        for mod, line in imports_of(f):
            assert not mod.startswith("pipelines"), f"{f}:{line}"
