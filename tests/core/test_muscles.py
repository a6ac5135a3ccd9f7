"""Muscles: derived values (SPEC 2.1), apportioning and its editing rules (SPEC 2.2),
save checks, fiber-type database changes (SPEC 2.3)."""
import pytest

import vm_core
from vm_core import shipped
from vm_core.apportion import (apportion_default, apportion_equal, apportion_geometric, format_method,
                               parse_method)
from vm_core.errors import MappingError, ValidationError
from vm_core.fibertypes import FiberTypeDatabase
from vm_core.muscles import Muscle, MuscleDatabase, derived, parse_fraction_units


@pytest.fixture
def human():
    return shipped.open_untitled(shipped.HUMAN)


@pytest.fixture
def mdb(human):
    db = MuscleDatabase(human)
    db.add_muscle(Muscle("Brachialis", 140, 9, 5.5, 17, 0.8))
    return db


def test_brachialis_manual_example(mdb):
    """Manual: 50 % S in 2 units, 50 % FF in 3 (ranks 2 and 3) -> 21.4/28.6 % and 13.3/16.7/20 %."""
    mdb.set_fraction_units(0, "S", 0.5, 2)
    mdb.set_fraction_units(0, "F", 0.5, 3)
    m = mdb[0]
    assert m.alloc["S"].units == pytest.approx([0.21429, 0.28571], abs=1e-5)
    assert m.alloc["F"].units == pytest.approx([0.13333, 0.16667, 0.2], abs=1e-5)
    assert m.alloc["S"].method == "default"


def test_derived_values_match_fixture(reference_dir):
    db = vm_core.load(reference_dir / "sample_muscles_original_layout.mat")
    b = db.derived("Brachialis")
    assert b.pcsa == pytest.approx(140 / (1.06 * 9))
    assert b.f0 == pytest.approx(466.66666667, rel=1e-9)
    assert b.lmax == pytest.approx(1.3041305, rel=1e-7)
    assert db.load_report == []


def test_lmax_by_hand(human):
    import math
    g = human.general
    p = g.c1 * g.k1 * math.log(math.exp((1 - g.Lr1) / g.k1) + 1)
    lse = g.kT * math.log(math.exp(p / (g.cT * g.kT)) - 1) + g.LrT
    m = Muscle("x", 122.4, 13.8, 4.2, 18.4)
    assert derived(m, g).lmax == pytest.approx((18.4 - 4.2 * lse) / 13.8, rel=1e-14)
    assert derived(m, g).f0 == pytest.approx(122.4 / (1.06 * 13.8) * 31.8)


def test_apportion_rules():
    assert apportion_equal(0.6, 3) == pytest.approx([0.2, 0.2, 0.2])
    g = apportion_geometric(1.0, 3, 0.2)
    assert g[1] / g[0] == pytest.approx(1.2) and sum(g) == pytest.approx(1.0)
    s = apportion_geometric(0.5, 4, -0.1)
    assert s[1] / s[0] == pytest.approx(0.9) and sum(s) == pytest.approx(0.5)
    with pytest.raises(ValidationError):
        apportion_geometric(0.5, 3, -1)
    with pytest.raises(ValidationError, match="'X'"):
        apportion_default(0.5, 3, -1, "X")
    assert apportion_default(0.3, 0, 2) == []


def test_method_strings():
    assert format_method("geometric", 0.2) == "0.2-geometric"
    assert format_method("geometric", -0.1) == "-0.1-geometric"
    assert parse_method("0.2-geometric") == ("geometric", 0.2)
    assert parse_method("-0.1-geometric") == ("geometric", -0.1)
    assert parse_method("manual") == ("manual", 0.0)
    with pytest.raises(ValueError):
        parse_method("bogus")


def test_changing_p_or_n_reapportions_with_method(mdb):
    mdb.set_fraction_units(0, "S", 0.5, 4)
    mdb.apply_method([0], ["S"], "geometric", 0.2)
    mdb.set_fraction_units(0, "S", 0.6)
    a = mdb[0].alloc["S"]
    assert a.method == "geometric" and sum(a.units) == pytest.approx(0.6)
    assert a.units[1] / a.units[0] == pytest.approx(1.2)
    mdb.set_fraction_units(0, "S", 0.6, 5)
    assert len(a.units) == 5 and a.units[4] / a.units[3] == pytest.approx(1.2)


def test_manual_p_change_scales_units(mdb):
    mdb.set_fraction_units(0, "S", 0.5, 2)
    mdb.set_unit(0, "S", 0, 0.1)
    a = mdb[0].alloc["S"]
    assert a.method == "manual" and a.fraction == pytest.approx(0.1 + 0.2857142857)
    mdb.set_fraction_units(0, "S", 0.77142857142 )
    assert a.units == pytest.approx([0.2, 0.57142857], abs=1e-7) and a.method == "manual"


def test_manual_n_change_falls_back_to_default_and_says_so(mdb):
    mdb.set_fraction_units(0, "S", 0.5, 2)
    mdb.set_unit(0, "S", 0, 0.1)
    msg = mdb.set_fraction_units(0, "S", 0.5, 3)
    assert msg and "default" in msg
    a = mdb[0].alloc["S"]
    assert a.method == "default" and a.units == pytest.approx(apportion_default(0.5, 3, 2))


def test_units_for_a_type_that_had_none_use_default(mdb):
    mdb[0].alloc["F"] = vm_core.Allocation(0, 0, [], "equal")
    mdb.set_fraction_units(0, "F", 0.5, 3)
    assert mdb[0].alloc["F"].method == "default"


def test_method_applied_to_several_muscles(mdb):
    mdb.add_muscle(Muscle("B2", 100, 10, 10, 22, 0.8))
    for i in (0, 1):
        mdb.set_fraction_units(i, "S", 0.5, 3)
        mdb.set_fraction_units(i, "F", 0.5, 3)
    mdb.apply_method([0, 1], ["S", "F"], "equal")
    for i in (0, 1):
        for ft in ("S", "F"):
            assert mdb[i].alloc[ft].units == pytest.approx([0.5 / 3] * 3)
            assert mdb[i].alloc[ft].method == "equal"


@pytest.mark.parametrize("field,bad", [("mass", 0), ("mass", -1), ("L0", 0), ("L0T", -2), ("Lpath", 0),
                                       ("Ur", 0), ("Ur", 1), ("Ur", 1.5), ("mass", "heavy"),
                                       ("L0", float("nan")), ("Lpath", float("inf"))])
def test_muscle_entry_rules(mdb, field, bad):
    before = mdb[0].to_dict()
    with pytest.raises(ValidationError) as e:
        mdb.set_muscle_field(0, field, bad)
    assert "Brachialis" in str(e.value)
    assert mdb[0].to_dict() == before


def test_empty_l0t_means_0_1(mdb):
    mdb.set_muscle_field(0, "L0T", "")
    assert mdb[0].L0T == 0.1


@pytest.mark.parametrize("p,n", [(1.5, 2), (-0.1, 2), (0.5, 0), (0.5, 2.5), (0.5, -1), ("x", 2)])
def test_allocation_entry_rules(mdb, p, n):
    with pytest.raises(ValidationError):
        mdb.set_fraction_units(0, "S", p, n)
    assert "S" not in mdb[0].alloc or not mdb[0].alloc["S"].used


def test_parse_fraction_units():
    assert parse_fraction_units("0.5/2") == (0.5, 2)
    assert parse_fraction_units(" 0.25 / 10 ") == (0.25, 10)
    assert parse_fraction_units("0.3") == (0.3, -1)
    with pytest.raises(ValidationError):
        parse_fraction_units("0.5/2.5")
    with pytest.raises(ValidationError):
        parse_fraction_units("half/2")


def test_save_checks_and_their_choices(mdb):
    mdb.set_fraction_units(0, "S", 0.5, 2)
    mdb.set_fraction_units(0, "F", 0.7, 3)
    issues = mdb.save_issues()
    assert [i.kind for i in issues] == ["fractions"]
    assert issues[0].choices == ("rescale", "as-is", "cancel")
    assert mdb.apply_save_choice(issues[0], "cancel") is False
    assert mdb.apply_save_choice(issues[0], "as-is") is True
    assert sum(a.fraction for a in mdb[0].alloc.values()) == pytest.approx(1.2)
    assert mdb.apply_save_choice(issues[0], "rescale") is True
    m = mdb[0]
    assert m.alloc["S"].fraction == pytest.approx(0.5 / 1.2) and m.alloc["F"].fraction == pytest.approx(0.7 / 1.2)
    assert sum(m.alloc["F"].units) == pytest.approx(m.alloc["F"].fraction)
    assert mdb.save_issues() == []


def test_unit_sum_check(mdb):
    mdb.set_fraction_units(0, "S", 0.5, 2)
    mdb.set_fraction_units(0, "F", 0.5, 3)
    mdb[0].alloc["F"].units = [0.1, 0.1, 0.1]  # as a file might hold them
    issues = mdb.save_issues()
    assert [i.kind for i in issues] == ["units"] and issues[0].fiber_type == "F"
    mdb.apply_save_choice(issues[0], "rescale")
    assert mdb[0].alloc["F"].units == pytest.approx([0.5 / 3] * 3)


def test_within_tolerance_is_fine(mdb):
    mdb.set_fraction_units(0, "S", 0.5, 2)
    mdb.set_fraction_units(0, "F", 0.505, 3)
    assert mdb.save_issues() == []


def test_zero_unit_warning_and_duplicates(mdb):
    mdb.set_fraction_units(0, "S", 0.5, 2)
    mdb.set_fraction_units(0, "F", 0.5, 3)
    mdb.set_unit(0, "F", 0, 0.0)
    mdb.set_fraction_units(0, "F", 0.5)
    mdb.add_muscle(mdb[0])
    kinds = [i.kind for i in mdb.save_issues()]
    assert "duplicate-names" in kinds and "zero-units" in kinds
    with pytest.raises(ValidationError, match="unique"):
        mdb.save("/tmp/never-written.json")


def test_columns_follow_rank_and_move_with_it(mdb):
    mdb.set_fraction_units(0, "S", 0.5, 2)
    assert mdb.columns() == ["SS", "S", "F"]
    assert mdb.used_columns() == ["S"]
    mdb.fiber_type_db["S"].recruitment_rank = 5
    assert mdb.columns() == ["SS", "F", "S"]
    assert mdb[0].allocation("S").text() == "0.5/2"


def test_change_fiber_type_db_by_name(mdb):
    mdb.set_fraction_units(0, "S", 0.5, 2)
    mdb.set_fraction_units(0, "F", 0.5, 3)
    feline = shipped.open_untitled(shipped.FELINE)
    assert mdb.mapping_needed(feline) == ([], ["SS"])
    mdb.change_fiber_type_db(feline, {}, "feline.json")
    assert mdb.fiber_type_db is feline and mdb[0].alloc["S"].text() == "0.5/2"


def test_change_fiber_type_db_with_mapping(mdb):
    mdb.set_fraction_units(0, "S", 0.5, 2)
    mdb.set_fraction_units(0, "F", 0.5, 3)
    other = shipped.open_untitled(shipped.FELINE)
    other["F"].name = "FF"
    other["S"].name = "FR"
    missing, available = mdb.mapping_needed(other)
    assert missing == ["S", "F"] and available == ["SS", "FR", "FF"]
    with pytest.raises(MappingError):
        mdb.change_fiber_type_db(other, {"S": "FR"})
    mdb.change_fiber_type_db(other, {"S": "FR", "F": "FF"})
    assert mdb[0].alloc["FF"].units == pytest.approx([0.13333, 0.16667, 0.2], abs=1e-5)


def test_change_refused_when_too_few_types(mdb):
    mdb.set_fraction_units(0, "S", 0.5, 2)
    mdb.set_fraction_units(0, "F", 0.5, 3)
    small = FiberTypeDatabase([shipped.open_untitled(shipped.FELINE)["SS"]])
    small[0].name = "X"
    old = mdb.fiber_type_db
    with pytest.raises(MappingError, match="old database is kept"):
        mdb.mapping_needed(small)
    with pytest.raises(MappingError):
        mdb.change_fiber_type_db(small, {"S": "X"})
    assert mdb.fiber_type_db is old and mdb[0].alloc["F"].text() == "0.5/3"


def test_paste_muscle_between_databases(mdb):
    mdb.set_fraction_units(0, "S", 0.5, 2)
    other = MuscleDatabase(shipped.open_untitled(shipped.FELINE))
    i = other.paste_muscle(mdb[0])
    assert other[i].name == "Brachialis" and other[i].alloc["S"].units == mdb[0].alloc["S"].units
    assert other.paste_muscle(mdb[0]) == 1 and other[1].name == "Brachialis (2)"
    renamed = FiberTypeDatabase([shipped.open_untitled(shipped.FELINE)["F"]])
    with pytest.raises(MappingError, match="S"):
        MuscleDatabase(renamed).paste_muscle(mdb[0])


def test_check_for_model(mdb):
    with pytest.raises(ValidationError):
        mdb.check_for_model("Brachialis")  # no fiber type has P > 0
    mdb.set_fraction_units(0, "S", 0.5, 2)
    mdb.set_fraction_units(0, "F", 0.5, 3)
    assert mdb.check_for_model("Brachialis") == []
    mdb.fiber_type_db["F"].Tf3 = 0
    with pytest.raises(ValidationError, match="Tf3"):
        mdb.check_for_model("Brachialis")


def test_stored_units_off_rule_are_reported(reference_dir, tmp_path):
    db = vm_core.load(reference_dir / "sample_muscles_original_layout.mat")
    db["Brachialis"].alloc["S"].units = [0.25, 0.25]
    db.save(tmp_path / "m.json")
    back = vm_core.load(tmp_path / "m.json", fiber_types=db.fiber_type_db)
    assert back["Brachialis"].alloc["S"].units == [0.25, 0.25]  # stored units win
    assert any("Brachialis" in r and "S" in r for r in back.load_report)
