"""Importing a fiber type from a database with another sarcomere length."""
import pytest

from vm_core import commands as C
from vm_core import shipped


def test_import_with_fl_rescale_matches_the_other_species():
    feline, human = shipped.open_untitled(shipped.FELINE), shipped.open_untitled(shipped.HUMAN)
    target = shipped.open_untitled(shipped.HUMAN)
    pe2 = (target.general.k2, target.general.Lr2)
    cmd = C.PasteFiberType(target, feline["F"], None, from_sarcomere_length=feline.general.sarcomere_length,
                           verb="Import")
    cmd.redo()
    new = target.fiber_types[-1]
    assert new.name == "F (2)"
    assert new.FL_omega == pytest.approx(human["F"].FL_omega, rel=1e-12)
    assert (target.general.k2, target.general.Lr2) == pe2  # PE2 belongs to the database
    cmd.undo()
    assert target == human


def test_import_without_rescale_keeps_fl():
    feline, target = shipped.open_untitled(shipped.FELINE), shipped.open_untitled(shipped.HUMAN)
    C.PasteFiberType(target, feline["S"], 0).redo()
    assert target[0].name == "S (2)" and target[0].FL_omega == feline["S"].FL_omega
