"""The one muscle <-> stimulation channel / side mapping (models/muscles/channels.yaml).

Muscles and channels are addressed ``'<name>_<side>'`` with side ``r`` or ``l``
(:func:`split_side`, never by slicing characters). :data:`CHANNEL_MUSCLES` says which
muscle-set muscles a channel's electrodes recruit; :func:`channel_of` gives the channel of a
muscle-set muscle or of an identified group (an identified group drives its own channel).
"""

from __future__ import annotations

from functools import lru_cache

from fesmsk.errors import InputError

__all__ = ["SIDES", "split_side", "with_side", "channel_of", "muscles_of", "channel_map",
           "identified_channel"]

SIDES = ("r", "l")


@lru_cache(maxsize=1)
def channel_map() -> dict:
    """{'channels': {channel: (muscle, ...)}, 'identified': {group: channel}} from models/."""
    from fesmsk.params import load_yaml  # noqa: PLC0415
    doc = load_yaml("muscles/channels.yaml")
    if tuple(doc.get("sides", ())) != SIDES:
        raise InputError("models/muscles/channels.yaml:sides", doc.get("sides"), "[r, l]")
    chans = {str(c): tuple(map(str, ms)) for c, ms in doc["channels"].items()}
    ident = {str(g): str(c) for g, c in doc["identified_groups"].items()}
    bad = sorted(set(ident.values()) - set(chans))
    if bad:
        raise InputError("models/muscles/channels.yaml:identified_groups", bad,
                         f"channels among {', '.join(chans)}")
    return {"channels": chans, "identified": ident}


def _names():
    return tuple(channel_map()["channels"])


def split_side(name: str, field: str = "muscle") -> tuple[str, str]:
    """('rect_fem', 'r') of 'rect_fem_r'; InputError for a name without a side suffix."""
    base, sep, side = str(name).rpartition("_")
    if not sep or not base or side not in SIDES:
        raise InputError(field, name, "must be '<name>_r' or '<name>_l'")
    return base, side


def with_side(base: str, side: str) -> str:
    if side not in SIDES:
        raise InputError("side", side, "r or l")
    return f"{base}_{side}"


def channel_of(muscle_base: str) -> str:
    """The channel of a muscle-set muscle (without side) or of an identified group."""
    m = channel_map()
    for ch, ms in m["channels"].items():
        if muscle_base in ms:
            return ch
    ch = m["identified"].get(str(muscle_base).lower())
    if ch is not None:
        return ch
    known = [x for ms in m["channels"].values() for x in ms] + list(m["identified"])
    raise InputError("muscle", muscle_base, f"is under no stimulation channel; stimulable: "
                     f"{', '.join(known)} (+ '_r'/'_l')")


def identified_channel(group: str) -> str | None:
    """The channel of an identified muscle group, or None."""
    return channel_map()["identified"].get(str(group).lower())


def muscles_of(channel: str) -> tuple[str, ...]:
    """The muscle-set muscles (without side) a channel's electrodes recruit."""
    try:
        return channel_map()["channels"][channel]
    except KeyError:
        raise InputError("channel", channel, f"one of {', '.join(_names())}") from None
