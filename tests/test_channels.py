"""The one muscle <-> channel / side mapping (models/muscles/channels.yaml, fesmsk.muscles.
channels) and every place that used to write it out: the expected values are Rothe 2001's
three channels (sec. 3.3) with Ramos 2017's grouping (ch. 6), written here independently."""

from __future__ import annotations

import pytest

from fesmsk.errors import InputError
from fesmsk.muscles.channels import channel_of, muscles_of, split_side, with_side

EXPECTED = {"quadriceps": ("rect_fem", "vasti"), "hamstrings": ("hamstrings", "bifemsh"),
            "gluteals": ("glut_max",)}


def test_channels_from_models():
    for ch, ms in EXPECTED.items():
        assert muscles_of(ch) == ms
        for m in ms:
            assert channel_of(m) == ch
    assert channel_of("vastus_lateralis") == "quadriceps"      # an identified group
    assert channel_of("biceps_femoris") == "hamstrings"
    with pytest.raises(InputError, match="no stimulation channel"):
        channel_of("soleus")
    with pytest.raises(InputError, match="one of"):
        muscles_of("calves")


@pytest.mark.parametrize("name,expected", [("rect_fem_r", ("rect_fem", "r")),
                                           ("glut_max_l", ("glut_max", "l")),
                                           ("quadriceps_r", ("quadriceps", "r"))])
def test_split_side(name, expected):
    assert split_side(name) == expected
    assert with_side(*expected) == name


@pytest.mark.parametrize("bad", ["vasti", "vasti_x", "_r", "r", "vasti-r"])
def test_split_side_refuses(bad):
    with pytest.raises(InputError, match="'<name>_r' or '<name>_l'"):
        split_side(bad)


def test_every_former_copy_reads_the_one_map():
    from fesmsk.control.windows import CHANNEL_MUSCLES
    from fesmsk.ocp.predictive.rowing import MUSCLE_GROUPS
    from fesmsk.plants import muscle_channel
    from fesmsk.plants.identified import GROUP_CHANNELS
    from fesmsk.viz.result_view import GROUP_PATHS
    assert CHANNEL_MUSCLES == EXPECTED == GROUP_PATHS
    assert MUSCLE_GROUPS == {k: EXPECTED[k] for k in ("quadriceps", "hamstrings")}
    assert GROUP_CHANNELS["quadriceps"] == "quadriceps"
    assert GROUP_CHANNELS["biceps_femoris"] == "hamstrings"
    assert muscle_channel("bifemsh_l") == "hamstrings"
    with pytest.raises(InputError):
        muscle_channel("bifemsh")
