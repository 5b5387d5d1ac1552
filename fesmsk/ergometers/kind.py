"""The ergometer's one name: ``cycle`` or ``rowing`` — in the CLI (``--ergometer``), in files
(model.json, specs) and on the plant (``Plant.kind``) and the assembly
(``AssembledModel.kind``)."""

from __future__ import annotations

from enum import Enum

from fesmsk.errors import InputError


class Ergometer(str, Enum):
    """A ``str`` enum: ``Ergometer.CYCLE == "cycle"``, and it serialises as its value."""

    CYCLE = "cycle"
    ROWING = "rowing"

    def __str__(self) -> str:
        return self.value

    @classmethod
    def of(cls, value) -> "Ergometer":
        """The member named by ``value`` (an Ergometer or its string); InputError otherwise."""
        try:
            return cls(value)
        except ValueError:
            raise InputError("ergometer", value, "cycle or rowing") from None
