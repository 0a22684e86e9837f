"""The registry of emitters: target names, program suffixes, checks, the functions loaded on use."""

from __future__ import annotations

import pytest

from robtest.emit import (DEFAULT_TARGETS, EMITTERS, PROGRAM_CHECKS, SUFFIXES, get_emitter, get_program_check,
                          program_file_names, program_files)
from robtest.errors import EmitError
from robtest.scene.model import ProgramSpec

from emit_plans import arm_plan, fig3_plan

TARGETS = {"rapid", "urscript", "krl", "fanuc", "abb_mpe"}


def test_every_target_has_a_suffix_a_check_and_an_emitter():
    assert set(EMITTERS) == set(SUFFIXES) == set(PROGRAM_CHECKS) == TARGETS
    assert set(DEFAULT_TARGETS) <= TARGETS
    for target in EMITTERS:
        emit = get_emitter(target)
        assert callable(emit) and emit.__name__ == f"emit_{target}"
        assert get_program_check(target)(ProgramSpec()) is not None


@pytest.mark.parametrize("target", ["kuka", None, ""])
def test_an_unknown_target_is_an_emit_error(target):
    with pytest.raises(EmitError, match="unknown target .* \\(known: abb_mpe, fanuc, krl, rapid, urscript\\)"):
        get_emitter(target)


def test_file_names_follow_the_suffixes_krl_writes_two_files():
    assert program_file_names("cell", ["krl", "fanuc", "abb_mpe"]) == ["cell.src", "cell.dat", "cell.ls",
                                                                       "cell_abb_mpe.py"]
    files = program_files(arm_plan("kuka_kr6_r900_2", ProgramSpec(module="cell")), ["krl"])
    assert list(files) == ["cell.src", "cell.dat"]
    assert files["cell.src"].startswith("DEF cell( )") and files["cell.dat"].startswith("DEFDAT cell")


def test_a_plan_without_trajectory_has_no_programs():
    plan = fig3_plan()
    empty = type(plan)(**{**plan.__dict__, "path": (), "waypoints": ()})
    assert program_files(empty, ["rapid", "urscript"]) == {}
