"""Provenance of an identification result: a content hash of its inputs and options.

``params.json`` records ``provenance.key_sha256``: the SHA-256 of the SHA-256 of each input
file (subject.json, trials.csv, pulses.csv, torque.csv: contents, not names or times), of the
complete resolved :class:`~.steps.IdentificationConfig` (defaults included, so a changed
default is a changed option) and of the result format version. A re-run redoes a subject
unless its folder holds a params.json with the same key and no STALE.json: changed data,
the same folder name from another place, other options or a newer result format all redo it.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from pathlib import Path

from fesmsk.io.outset import sha256_file

INPUT_FILES = ("subject.json", "trials.csv", "pulses.csv", "torque.csv")


def input_digests(subject_dir) -> dict[str, str]:
    """SHA-256 of each input file of a subject folder ("missing" for an absent one)."""
    d = Path(subject_dir)
    return {f: (sha256_file(d / f) if (d / f).is_file() else "missing") for f in INPUT_FILES}


def _plain(obj):
    if dataclasses.is_dataclass(obj):
        return {f.name: _plain(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    if isinstance(obj, dict):
        return {str(k): _plain(v) for k, v in obj.items()}
    return obj


def options_dict(config: dict | None) -> dict:
    """The complete identification options (every field of IdentificationConfig, resolved)."""
    from fesmsk.ocp.identification.steps import IdentificationConfig  # noqa: PLC0415
    return _plain(IdentificationConfig(**(config or {})))


def provenance(subject_dir, config: dict | None) -> dict:
    """{key_sha256, inputs_sha256, options, result_version, source} of one subject's run."""
    from fesmsk.ocp.identification.report import RESULT_VERSION  # noqa: PLC0415
    inputs = input_digests(subject_dir)
    opts = options_dict(config)
    blob = json.dumps({"inputs": inputs, "options": opts, "result_version": RESULT_VERSION},
                      sort_keys=True, default=repr)
    return {"key_sha256": hashlib.sha256(blob.encode()).hexdigest(), "inputs_sha256": inputs,
            "options": opts, "result_version": RESULT_VERSION,
            "source": str(Path(subject_dir).resolve())}


def is_current(dest, key: str) -> dict | None:
    """The params.json of ``dest`` if it was made from inputs and options with ``key`` and is
    not marked stale; else None."""
    from fesmsk.io.outset import STALE_NAME  # noqa: PLC0415
    dest = Path(dest)
    if (dest / STALE_NAME).exists():
        return None
    try:
        params = json.loads((dest / "params.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    prov = params.get("provenance") if isinstance(params, dict) else None
    return params if isinstance(prov, dict) and prov.get("key_sha256") == key else None
