"""Error types of fesmsk: bad input names its field and allowed range; failed solves their status."""

from __future__ import annotations

import math
from typing import Any


class FesmskError(Exception):
    """Base class of every error fesmsk raises on purpose."""


class InputError(FesmskError, ValueError):
    """Invalid user input. The message names the field, the value and what is allowed.

    ``where`` optionally locates the problem (a file and row, a crank angle, a seat position).
    """

    def __init__(self, field: str, value: Any, allowed: str, where: str | None = None):
        field = str(field)
        if not field.isprintable():        # a key with a control character stays one line
            field = field.encode("unicode_escape").decode("ascii")
        self.field = field
        self.value = value
        self.allowed = allowed
        self.where = where
        loc = f" at {where}" if where else ""
        super().__init__(f"{field} = {value!r}{loc}: {allowed}")

    def __reduce__(self):
        # picklable with its fields, so errors raised in process-pool workers reach the parent
        return (self.__class__, (self.field, self.value, self.allowed, self.where))


class InfeasibleError(InputError):
    """A geometric or physical constraint cannot be met (seat geometry, reach, joint limits)."""


class SolverError(FesmskError, RuntimeError):
    """A numerical solve failed. ``status`` carries the solver's own status (e.g. IPOPT's)."""

    def __init__(self, message: str, status: str | None = None, stats: dict | None = None):
        self.message = message
        self.status = status
        self.stats = stats or {}
        super().__init__(f"{message} (solver status: {status})" if status else message)

    def __reduce__(self):
        # picklable with status and stats, so failed solves in pool workers keep IPOPT's status
        return (self.__class__, (self.message, self.status, self.stats))


def check_range(field: str, value: float, lo: float | None = None, hi: float | None = None,
                unit: str = "", where: str | None = None) -> float:
    """Return ``float(value)`` if it is finite and inside [lo, hi], else raise :class:`InputError`."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(field, value, "must be a number", where) from None
    u = f" {unit}" if unit else ""
    if not math.isfinite(v):
        raise InputError(field, value, "must be finite (not NaN or inf)", where)
    if (lo is not None and v < lo) or (hi is not None and v > hi):
        lo_s = "-inf" if lo is None else f"{lo:g}"
        hi_s = "inf" if hi is None else f"{hi:g}"
        raise InputError(field, value, f"must lie in [{lo_s}, {hi_s}]{u}", where)
    return v


def check_choice(field: str, value: str, choices) -> str:
    """Return ``value`` if it is one of ``choices``, else raise :class:`InputError` listing them."""
    choices = list(choices)
    if value not in choices:
        raise InputError(field, value, f"must be one of {', '.join(map(str, choices))}")
    return value
