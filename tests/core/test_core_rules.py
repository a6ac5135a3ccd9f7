"""Rules the apps rely on (SPEC 2.2, 6): the unit-count limit at entry, the
Lmax plausibility rule, and the naming rule of a .mat muscle database."""
import os
import tracemalloc

import pytest

import vm_core
from vm_core import commands as C
from vm_core import shipped
from vm_core.errors import ValidationError
from vm_core.io import FiberTypeCopyConflict, mat_fiber_type_plan
from vm_core.limits import LMAX_PLAUSIBLE, MAX_UNITS_PER_TYPE, check_unit_count, lmax_plausible
from vm_core.model import ModelError
from vm_core.muscles import Muscle, MuscleDatabase, parse_fraction_units


@pytest.fixture
def mdb():
    db = MuscleDatabase(vm_core.load(shipped.path(shipped.HUMAN)))
    db.add_muscle(Muscle("Brachialis", 140, 9, 5.5, 17, 0.8))
    db.set_fraction_units(0, "S", 0.5, 2)
    db.set_fraction_units(0, "F", 0.5, 3)
    return db


@pytest.mark.parametrize("n", [1001, 10**7, 10**400, 1e9])
def test_unit_count_over_the_limit_is_refused_before_allocating(mdb, n):
    tracemalloc.start()
    try:
        with pytest.raises(ValidationError, match="at most 1000 units per fiber type") as e:
            C.SetAllocation(mdb, 0, "S", 0.5, n).redo()
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 1e6            # nothing of that size was allocated
    assert "Brachialis" in str(e.value) and "units of S" in str(e.value)
    assert mdb[0].alloc["S"].n_units == 2 and len(mdb[0].alloc["S"].units) == 2   # old value kept


def test_the_limit_itself_is_accepted(mdb):
    mdb.set_fraction_units(0, "S", 0.5, MAX_UNITS_PER_TYPE)
    assert len(mdb[0].alloc["S"].units) == 1000


@pytest.mark.parametrize("text", ["0.5/1001", "0.5/1e7", "0.5/2.5", "0.5/-1", "0.5/1_5"])
def test_cell_text_refuses_bad_unit_counts(text):
    with pytest.raises(ValidationError) as e:
        parse_fraction_units(text, "muscle 'M'", "S")
    assert "muscle 'M'" in str(e.value)


def test_check_unit_count_accepts_whole_numbers():
    assert check_unit_count("m", "S", 3.0) == 3 and check_unit_count("m", "S", "12") == 12
    for bad in (2.7, -3, float("inf"), float("nan"), True, "x"):
        with pytest.raises(ValidationError):
            check_unit_count("m", "S", bad)


def test_lmax_plausible_interval():
    assert LMAX_PLAUSIBLE == (0.5, 1.8)
    assert lmax_plausible(0.5) and lmax_plausible(1.8) and lmax_plausible(1.3)
    assert not lmax_plausible(0.49) and not lmax_plausible(1.81) and not lmax_plausible(float("nan"))


def test_implausible_lmax_asks_save_as_is_or_cancel_naming_the_muscles(mdb):
    assert mdb.lmax_plausible(0) and not [i for i in mdb.save_issues() if i.kind == "lmax"]
    mdb.add_muscle(Muscle("Long path", 140, 9, 5.5, 40, 0.8))
    mdb.set_fraction_units(1, "S", 1.0, 2)
    assert not mdb.lmax_plausible(1)
    (iss,) = [i for i in mdb.save_issues() if i.kind == "lmax"]
    assert iss.choices == ("as-is", "cancel") and "Long path" in iss.message and "Brachialis" not in iss.message
    assert mdb.apply_save_choice(iss, "as-is") and not mdb.apply_save_choice(iss, "cancel")
    # an implausible but positive Lmax still builds (the export asks, naming it)
    assert vm_core.build_model(mdb, "Long path").lmax == pytest.approx(mdb.derived(mdb[1]).lmax)


@pytest.mark.parametrize("lpath", [1.0, 5.0])
def test_build_refuses_lmax_not_positive_naming_the_muscle(mdb, lpath):
    mdb.set_muscle_field(0, "Lpath", lpath)
    assert mdb.derived(mdb[0]).lmax <= 0
    with pytest.raises(ModelError, match="Brachialis.*Lmax"):
        vm_core.build_model(mdb, "Brachialis")


def test_mat_save_writes_a_mat_copy_of_a_json_fiber_type_database(mdb, tmp_path):
    plan = mat_fiber_type_plan(mdb, tmp_path / "m.mat")
    assert plan.write and not plan.conflict and plan.stored == "human_fiber_types.mat"
    written = mdb.save(tmp_path / "m.mat")
    assert written == [str(tmp_path / "m.mat"), str(tmp_path / "human_fiber_types.mat")]
    back = vm_core.load(tmp_path / "m.mat")
    assert back.fiber_type_path == "human_fiber_types.mat"
    assert back.fiber_type_db == mdb.fiber_type_db and back == mdb
    # the copy now exists and is the same database: saving again writes only the muscles
    assert not mat_fiber_type_plan(mdb, tmp_path / "m.mat").write
    assert mdb.save(tmp_path / "m.mat") == [str(tmp_path / "m.mat")]


def test_mat_save_refuses_to_replace_a_different_file_unless_told(mdb, tmp_path):
    other = shipped.open_untitled(shipped.FELINE)
    other.save(tmp_path / "human_fiber_types.mat")
    before = (tmp_path / "human_fiber_types.mat").read_bytes()
    plan = mat_fiber_type_plan(mdb, tmp_path / "m.mat")
    assert plan.conflict and plan.path == str(tmp_path / "human_fiber_types.mat")
    with pytest.raises(FiberTypeCopyConflict, match="human_fiber_types.mat"):
        mdb.save(tmp_path / "m.mat")
    assert not (tmp_path / "m.mat").exists() and (tmp_path / "human_fiber_types.mat").read_bytes() == before
    assert len(mdb.save(tmp_path / "m.mat", replace_fiber_types=True)) == 2
    assert vm_core.load(tmp_path / "human_fiber_types.mat") == mdb.fiber_type_db


def test_mat_fiber_types_are_named_not_copied(mdb, tmp_path):
    ft = mdb.fiber_type_db
    os.mkdir(tmp_path / "ft")
    ft.save(tmp_path / "ft" / "mine.mat")
    plan = mat_fiber_type_plan(mdb, tmp_path / "m.mat")
    assert not plan.write and plan.stored == os.path.join("ft", "mine.mat")
    assert mdb.save(tmp_path / "m.mat") == [str(tmp_path / "m.mat")]
    assert vm_core.load(tmp_path / "m.mat").fiber_type_db.path == str(tmp_path / "ft" / "mine.mat")


def test_database_size_limits_at_entry(mdb):
    from vm_core.limits import MAX_FIBER_TYPES, MAX_MUSCLES
    ft = mdb.fiber_type_db
    while len(ft.fiber_types) < MAX_FIBER_TYPES:
        ft.add_copy()
    with pytest.raises(ValidationError, match="at most 100 fiber types"):
        ft.add_copy()
    with pytest.raises(ValidationError, match="at most 100 fiber types"):
        C.PasteFiberType(ft, ft.fiber_types[0]).redo()
    assert len(ft.fiber_types) == MAX_FIBER_TYPES
    mdb.muscles.extend(Muscle(f"m{k}") for k in range(MAX_MUSCLES - len(mdb.muscles)))
    with pytest.raises(ValidationError, match="at most 10000 muscles"):
        C.AddMuscle(mdb).redo()
    assert len(mdb.muscles) == MAX_MUSCLES
