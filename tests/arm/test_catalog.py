"""The bundled arm catalog: every arm, its units and its provenance."""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from robtest.arm.catalog import arm_by_name, arm_from_parameters, arm_names, catalog_text
from robtest.errors import ArmError

OPW_ARMS = [n for n in arm_names() if arm_by_name(n).kind == "opw"]


def test_the_catalog_has_the_13_opw_arms_and_the_ur5e():
    assert len(OPW_ARMS) == 13
    assert [n for n in arm_names() if n not in OPW_ARMS] == ["ur5e"]
    vendors = {arm_by_name(n).vendor for n in arm_names()}
    assert vendors == {"ABB", "KUKA", "FANUC", "Universal Robots"}


@pytest.mark.parametrize("name", arm_names())
def test_every_arm_keeps_its_source_and_limits(name):
    arm = arm_by_name(name)
    assert arm.source, "the catalog must say where the numbers come from"
    for ref in arm.source.values():
        if isinstance(ref, dict):
            assert "repo" in ref and "path" in ref
    assert arm.lower_deg.shape == arm.upper_deg.shape == arm.max_speed_dps.shape == (6,)
    assert np.all(arm.lower_deg < arm.upper_deg)
    assert np.all(arm.max_speed_dps > 0)


@pytest.mark.parametrize("name", OPW_ARMS)
def test_lengths_are_converted_to_millimetres(name):
    raw = yaml.safe_load(catalog_text())["opw_arms"][name]["opw"]
    arm = arm_by_name(name)
    for key, metres in raw.items():
        assert getattr(arm.opw, key) == pytest.approx(metres * 1000.0)
    assert 200 < arm.opw.c2 < 2000  # millimetres, not metres


def test_fanuc_notes_are_kept():
    arm = arm_by_name("fanuc_lrmate200id")
    assert "J23_factor" in arm.notes["j2_j3_coupling"]
    assert "0.330" in arm.notes["frame_note"]


def test_ur5e_dh_in_millimetres():
    arm = arm_by_name("ur5e")
    assert arm.kind == "dh"
    assert arm.dh.a[1] == pytest.approx(-425.0) and arm.dh.d[0] == pytest.approx(162.5)


def test_unknown_name_says_the_close_ones():
    with pytest.raises(ArmError, match=r"unknown arm 'abb_irb240' \(did you mean 'abb_irb2400'"):
        arm_by_name("abb_irb240")


def test_inline_arm_checks_its_numbers():
    good = dict(lower_deg=[-1] * 6, upper_deg=[1] * 6, max_speed_dps=[1] * 6)
    opw = {"a1": 0, "a2": 0, "b": 0, "c1": 1, "c2": 1, "c3": 1, "c4": 1}
    assert arm_from_parameters(opw=opw, **good).kind == "opw"
    with pytest.raises(ArmError, match="exactly one"):
        arm_from_parameters(**good)
    with pytest.raises(ArmError, match="below its upper"):
        arm_from_parameters(opw=opw, **{**good, "lower_deg": [2] * 6})
    with pytest.raises(ArmError, match="speed"):
        arm_from_parameters(opw=opw, **{**good, "max_speed_dps": [0] * 6})
