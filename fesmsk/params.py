"""The one loader of parameter sets: YAML files in models/ -> frozen dataclasses with sources.

A parameter file is a YAML mapping. Keys carry their unit (``tau1_s``, ``pulse_width_us``);
a ``source`` key names the paper or table the values come from and travels with the object.
:func:`build` checks the keys against the dataclass fields: unknown or missing keys and
non-finite numbers raise :class:`~fesmsk.errors.InputError` naming the file and the field.
"""

from __future__ import annotations

import copy
import dataclasses
import math
from pathlib import Path
from typing import Any, Mapping, TypeVar

import yaml

from fesmsk._paths import model_file, models_dir
from fesmsk.errors import InputError

T = TypeVar("T")


def load_yaml(path: str | Path, field: str = "file") -> Any:
    """Read a YAML (or JSON) file; a path relative to nothing existing is looked up under models/.

    Every way the file can be unusable (missing, a folder, unreadable, not UTF-8, not YAML)
    raises :class:`InputError` naming ``field`` and the path."""
    p = Path(path)
    if not p.exists():
        try:
            p = model_file(*Path(path).parts)
        except FileNotFoundError:
            raise InputError(field, str(path), "no such file (looked as given and under "
                             "models/)") from None
    if not p.is_file():
        raise InputError(field, str(path), "is a folder, not a YAML file")
    key = _shipped_key(p)
    if key is not None and key in _SHIPPED:
        return copy.deepcopy(_SHIPPED[key])
    try:
        with open(p, encoding="utf-8") as fh:
            data = yaml.safe_load(fh)
        if key is not None:
            _SHIPPED[key] = copy.deepcopy(data)
        return data
    except yaml.YAMLError as exc:
        first = " ".join(str(exc).split())[:160]
        raise InputError(field, str(path), f"is not valid YAML ({first})") from None
    except UnicodeDecodeError:
        raise InputError(field, str(path), "is not a UTF-8 text file (binary?)") from None
    except OSError as exc:
        raise InputError(field, str(path), f"cannot be read ({exc.strerror})") from None


#: parsed shipped files (under models/), keyed by path, size and modification time: a study
#: that builds a controller per uncertainty draw parses its preset files once per process
_SHIPPED: dict = {}


def _shipped_key(p: Path):
    """(path, size, mtime) of a file under the models/ folder, else None (never cached)."""
    try:
        rp = p.resolve()
        rp.relative_to(models_dir().resolve())
        st = rp.stat()
    except (ValueError, OSError, FileNotFoundError):
        return None
    return str(rp), st.st_size, st.st_mtime_ns


def load_mapping(path: str | Path, field: str = "file") -> dict:
    """:func:`load_yaml` of a file that must hold a mapping (InputError otherwise)."""
    data = load_yaml(path, field)
    if not isinstance(data, Mapping):
        raise InputError(field, str(path), f"must be a YAML mapping (key: value), not "
                         f"{type(data).__name__}")
    return dict(data)


def build(cls: type[T], mapping: Mapping[str, Any], where: str = "") -> T:
    """Construct dataclass ``cls`` from ``mapping`` with strict key and value checks."""
    if not isinstance(mapping, Mapping):
        raise InputError(where or cls.__name__, type(mapping).__name__, "must be a mapping")
    fields = {f.name: f for f in dataclasses.fields(cls)}
    unknown = sorted(set(mapping) - set(fields))
    if unknown:
        raise InputError(f"{where}.{unknown[0]}" if where else unknown[0], mapping[unknown[0]],
                         f"unknown key for {cls.__name__}; allowed: {', '.join(fields)}")
    missing = [n for n, f in fields.items() if n not in mapping
               and f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING]
    if missing:
        raise InputError(f"{where}.{missing[0]}" if where else missing[0], None,
                         f"required key for {cls.__name__} is missing")
    for k, v in mapping.items():
        if isinstance(v, float) and not math.isfinite(v):
            raise InputError(f"{where}.{k}" if where else k, v, "must be finite")
    return cls(**dict(mapping))


def replace(obj: T, **changes) -> T:
    """A copy of frozen dataclass ``obj`` with some fields changed (descriptions never mutate)."""
    return dataclasses.replace(obj, **changes)
