"""One JSON codec for every run spec: frozen dataclasses <-> strict, versioned JSON.

A spec (``CyclingRun``, ``PredictiveStudy``, ...) is a frozen dataclass registered here with
:func:`spec_type` under a ``kind`` name. Its JSON form is::

    {"format": "fesmsk-spec", "format_version": 1, "kind": "cycling-run",
     "fesmsk_version": "...", "casadi_version": "...", "spec": {<fields>}}

Field names carry their units (``duration_s``, ``cadence_rpm``), as everywhere at fesmsk's
edges. Decoding is driven by the dataclass's type hints (nested specs, ``X | None``,
``tuple[T, ...]``, ``Literal[...]``, ``dict`` of JSON values, ``bool``/``int``/``float``/``str``):
a missing required field, an unknown key, a wrong type, a value outside a ``Literal`` or a
non-finite number raises one :class:`~fesmsk.errors.InputError` naming the field by its path
(``spec.controller.kp``) and what is allowed. A float field whose default is NaN ("not
given", e.g. a seat-study subject's age) is written as null and read back as NaN. NaN and infinities are not JSON and are refused
on writing too (``allow_nan=False``). Range checks belong to each spec's ``__post_init__`` and
use the same error type, so a spec read from a file gets exactly the checks a flag gets.

``from_json(to_json(s)) == s`` for every registered spec (tests/test_specs.py).
"""

from __future__ import annotations

import dataclasses
import json
import math
import types
import typing
from pathlib import Path
from typing import Any, Literal, Mapping

from fesmsk.errors import InputError

SPEC_FORMAT = "fesmsk-spec"
SPEC_VERSION = 1
SPEC_FILE = "spec.json"

_TYPES: dict[str, type] = {}
_KIND_OF: dict[type, str] = {}


def spec_type(kind: str):
    """Class decorator: register a frozen dataclass as a top-level spec named ``kind``."""
    def deco(cls):
        if not dataclasses.is_dataclass(cls):
            raise TypeError(f"{cls.__name__} is not a dataclass")
        _TYPES[kind] = cls
        _KIND_OF[cls] = kind
        return cls
    return deco


def registered() -> dict[str, type]:
    """The registered spec kinds (kind -> class): those of every module imported so far
    (the study specs register on ``import fesmsk.studies.specs``, which re-exports
    :func:`read_spec` and :func:`from_json` so that its kinds are always known)."""
    return dict(_TYPES)


def kind_of(spec) -> str:
    try:
        return _KIND_OF[type(spec)]
    except KeyError:
        raise TypeError(f"{type(spec).__name__} is not a registered spec") from None


# -- encoding -----------------------------------------------------------------------------

def encode(value) -> Any:
    """A dataclass / tuple / mapping / number as plain JSON values (fields in order)."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: (None if _nan_default(f) and _is_nan(getattr(value, f.name))
                         else encode(getattr(value, f.name)))
                for f in dataclasses.fields(value)}
    if isinstance(value, (tuple, list)):
        return [encode(v) for v in value]
    if isinstance(value, Mapping):
        return {str(k): encode(v) for k, v in value.items()}
    if isinstance(value, float) and not math.isfinite(value):
        raise InputError("spec", value, "holds a non-finite number (not JSON)")
    if hasattr(value, "item") and callable(value.item):     # numpy scalar
        return encode(value.item())
    return value


def _is_nan(x) -> bool:
    return isinstance(x, float) and math.isnan(x)


def _nan_default(f) -> bool:
    """A float field whose default NaN means "not given": written as null, read back as NaN."""
    return _is_nan(f.default)


def to_json(spec) -> dict:
    """The JSON document of a registered spec (with fesmsk's and CasADi's versions)."""
    import casadi  # noqa: PLC0415

    import fesmsk  # noqa: PLC0415
    return {"format": SPEC_FORMAT, "format_version": SPEC_VERSION, "kind": kind_of(spec),
            "fesmsk_version": fesmsk.__version__, "casadi_version": casadi.__version__,
            "spec": encode(spec)}


def dumps(spec) -> str:
    return json.dumps(to_json(spec), indent=2, allow_nan=False) + "\n"


def write_spec(path, spec) -> Path:
    """Write ``spec`` as strict JSON, atomically."""
    from fesmsk.io.atomic import atomic_write_text  # noqa: PLC0415
    p = Path(path)
    atomic_write_text(p, dumps(spec))
    return p


# -- decoding -----------------------------------------------------------------------------

def _type_name(tp) -> str:
    origin = typing.get_origin(tp)
    if origin is Literal:
        return "one of " + ", ".join(repr(a) for a in typing.get_args(tp))
    if origin in (typing.Union, types.UnionType):
        return " or ".join(_type_name(a) for a in typing.get_args(tp))
    if origin is tuple:
        return f"a list of {_type_name(typing.get_args(tp)[0])}"
    if origin in (dict, Mapping) or tp in (dict,):
        return "a JSON object"
    if tp is type(None):
        return "null"
    if dataclasses.is_dataclass(tp):
        return f"an object ({tp.__name__})"
    return {float: "a number", int: "an integer", bool: "true or false", str: "a string",
            Any: "any JSON value"}.get(tp, str(tp))


def decode(tp, value, where: str):
    """``value`` (plain JSON) as type ``tp``; InputError naming ``where`` otherwise."""
    origin = typing.get_origin(tp)
    if tp is Any:
        return _check_json(value, where)
    if origin in (typing.Union, types.UnionType):
        args = typing.get_args(tp)
        if value is None and type(None) in args:
            return None
        errors = []
        for a in args:
            if a is type(None):
                continue
            try:
                return decode(a, value, where)
            except InputError as exc:
                errors.append(exc)
        if len(errors) == 1:
            raise errors[0]
        raise InputError(where, value, f"must be {_type_name(tp)}")
    if origin is Literal:
        if value not in typing.get_args(tp) or isinstance(value, bool) != any(
                isinstance(a, bool) for a in typing.get_args(tp) if a == value):
            raise InputError(where, value, f"must be {_type_name(tp)}")
        return value
    if origin is tuple:
        if not isinstance(value, list):
            raise InputError(where, value, f"must be {_type_name(tp)}")
        args = typing.get_args(tp)
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(decode(args[0], v, f"{where}[{i}]") for i, v in enumerate(value))
        if len(args) != len(value):
            raise InputError(where, value, f"must be a list of {len(args)} values")
        return tuple(decode(a, v, f"{where}[{i}]") for i, (a, v) in enumerate(zip(args, value)))
    if origin in (dict, Mapping) or tp is dict:
        if not isinstance(value, dict):
            raise InputError(where, value, "must be a JSON object")
        vt = typing.get_args(tp)[1] if typing.get_args(tp) else Any
        return {str(k): decode(vt, v, f"{where}.{k}") for k, v in value.items()}
    if dataclasses.is_dataclass(tp):
        return decode_dataclass(tp, value, where)
    if tp is bool:
        if not isinstance(value, bool):
            raise InputError(where, value, "must be true or false")
        return value
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            if isinstance(value, float) and value.is_integer():
                return int(value)
            raise InputError(where, value, "must be an integer")
        return value
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise InputError(where, value, "must be a number")
        if not math.isfinite(value):
            raise InputError(where, value, "must be a finite number")
        return float(value)
    if tp is str:
        if not isinstance(value, str):
            raise InputError(where, value, "must be a string")
        return value
    raise TypeError(f"{where}: unsupported spec field type {tp!r}")   # a bug in a spec class


def _check_json(value, where):
    if isinstance(value, float) and not math.isfinite(value):
        raise InputError(where, value, "must be a finite number")
    if isinstance(value, list):
        for i, v in enumerate(value):
            _check_json(v, f"{where}[{i}]")
    if isinstance(value, dict):
        for k, v in value.items():
            _check_json(v, f"{where}.{k}")
    return value


def decode_dataclass(cls, value, where: str):
    if not isinstance(value, dict):
        raise InputError(where, value, f"must be {_type_name(cls)}")
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    unknown = sorted(set(value) - set(fields))
    if unknown:
        raise InputError(f"{where}.{unknown[0]}", value[unknown[0]],
                         f"is not a field of {cls.__name__} (fields: {', '.join(fields)})")
    kw = {}
    for name, f in fields.items():
        if name not in value:
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
                raise InputError(f"{where}.{name}", None, f"is required ({_type_name(hints[name])})")
            continue
        if value[name] is None and _nan_default(f):
            kw[name] = math.nan
            continue
        kw[name] = decode(hints[name], value[name], f"{where}.{name}")
    try:
        return cls(**kw)
    except InputError as exc:
        if exc.field.startswith(where):
            raise
        raise InputError(f"{where}.{exc.field}", exc.value, exc.allowed) from None


def from_json(doc) -> Any:
    """The spec of a JSON document written by :func:`to_json` (checked as described above)."""
    if not isinstance(doc, dict):
        raise InputError("spec", type(doc).__name__, "must be a JSON object")
    if doc.get("format") != SPEC_FORMAT:
        raise InputError("format", doc.get("format"), f"must be '{SPEC_FORMAT}'")
    v = doc.get("format_version")
    if not isinstance(v, int) or isinstance(v, bool) or not 1 <= v <= SPEC_VERSION:
        raise InputError("format_version", v, f"an integer in [1, {SPEC_VERSION}] (this "
                         "fesmsk reads spec versions up to that)")
    kind = doc.get("kind")
    if kind not in _TYPES:
        raise InputError("kind", kind, "one of " + ", ".join(sorted(_TYPES)))
    extra = sorted(set(doc) - {"format", "format_version", "kind", "fesmsk_version",
                               "casadi_version", "spec"})
    if extra:
        raise InputError(extra[0], doc[extra[0]], "is not a key of a spec file (keys: format, "
                         "format_version, kind, fesmsk_version, casadi_version, spec)")
    return decode_dataclass(_TYPES[kind], doc.get("spec"), "spec")


def loads(text: str):
    def _no_constants(c):
        raise InputError("spec", c, "holds a non-finite number (not strict JSON)")
    try:
        doc = json.loads(text, parse_constant=_no_constants)
    except json.JSONDecodeError as exc:
        raise InputError("spec", f"line {exc.lineno}", f"is not valid JSON ({exc.msg})") from None
    return from_json(doc)


def read_spec(path):
    """The spec in file ``path``; InputError naming the file and the field otherwise."""
    p = Path(path)
    if not p.is_file():
        raise InputError("SPEC", str(p), "no such file (a spec.json of a fesmsk result)")
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError("SPEC", str(p), f"is not readable ({exc})") from None
    try:
        return loads(text)
    except InputError as exc:
        raise InputError(f"{p}:{exc.field}", exc.value, exc.allowed) from None
