"""Property tests: random databases survive both file formats; any sequence of
edit commands, undone, gives back the identical database."""
import copy
import string

from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

import vm_core
from vm_core import commands as C
from vm_core import shipped
from vm_core.errors import MappingError, ValidationError
from vm_core.fibertypes import GENERAL_NUMERIC, NUMERIC_FIELDS, FiberType, FiberTypeDatabase, GeneralParameters
from vm_core.muscles import Allocation, Muscle, MuscleDatabase

SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
floats = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False, allow_infinity=False)
pos = st.floats(min_value=1e-3, max_value=1e3, allow_nan=False)
chars = string.ascii_letters + string.digits + " ._-()'"
names = st.text(chars, min_size=1, max_size=12).filter(lambda s: s.strip() == s and s)
row = st.text(chars, max_size=20).map(str.rstrip)
comments = st.one_of(st.text(chars, max_size=30), st.lists(row, min_size=2, max_size=4).map("\n".join))


@st.composite
def fiber_databases(draw):
    ns = draw(st.lists(names, min_size=1, max_size=5, unique=True))
    fts = []
    for n in ns:
        ft = FiberType(name=n, comments=draw(comments))
        for a in NUMERIC_FIELDS:
            setattr(ft, a, draw(floats))
        fts.append(ft)
    g = GeneralParameters(**{a: draw(floats) for a in GENERAL_NUMERIC})
    g.comments = draw(comments)
    return FiberTypeDatabase(fts, g)


@st.composite
def muscle_databases(draw):
    ftdb = draw(fiber_databases())
    mdb = MuscleDatabase(ftdb)
    for n in draw(st.lists(names, min_size=1, max_size=4, unique=True)):
        m = Muscle(n, draw(pos), draw(pos), draw(pos), draw(pos), draw(st.floats(0.01, 0.99)))
        for ft in ftdb.names():
            if draw(st.booleans()):
                k = draw(st.integers(1, 6))
                units = draw(st.lists(st.floats(0, 1), min_size=k, max_size=k))
                method = draw(st.sampled_from(["default", "equal", "manual", "geometric"]))
                m.alloc[ft] = Allocation(draw(st.floats(0.001, 1)), k, units, method,
                                         draw(st.floats(-0.5, 2)) if method == "geometric" else 0.0)
        mdb.muscles.append(m)
    mdb.recruitment = draw(st.sampled_from(list(vm_core.muscles.RECRUITMENT)))
    mdb.outputs = draw(st.lists(st.sampled_from(list(vm_core.muscles.OUTPUTS)), unique=True))
    mdb.comments = draw(comments)
    return mdb


@SETTINGS
@given(db=fiber_databases(), ext=st.sampled_from(["json", "mat"]))
def test_random_fiber_databases_round_trip(tmp_path, db, ext):
    p = tmp_path / f"db.{ext}"
    db.save(p)
    assert vm_core.load(p).get_state() == db.get_state()


@SETTINGS
@given(mdb=muscle_databases(), ext=st.sampled_from(["json", "mat"]))
def test_random_muscle_databases_round_trip(tmp_path, mdb, ext):
    import tempfile
    folder = Path(tempfile.mkdtemp(dir=tmp_path))   # one per example: a .mat save writes ft.mat beside it
    ft = folder / "ft.json"
    mdb.fiber_type_db.save(ft)
    p = folder / f"m.{ext}"
    mdb.save(p)
    back = vm_core.load(p)
    assert back == mdb
    assert back.fiber_type_db == mdb.fiber_type_db


# -- command sequences ---------------------------------------------------------

values = st.one_of(st.floats(-50, 50), st.sampled_from(["abc", float("nan"), 0, -1, 20, 2.7, "", 1e9]))


def fiber_command(draw, db):
    n = len(db.fiber_types)
    idx = draw(st.integers(0, max(n - 1, 0)))
    kind = draw(st.sampled_from(C.FIBER_TYPE_COMMANDS))
    if n == 0 and kind not in (C.AddFiberType, C.SetGeneralParameter, C.SetSarcomereLength, C.SetDatabaseComment):
        kind = C.AddFiberType
    if kind is C.SetFiberField:
        return C.SetFiberField(db, idx, draw(st.sampled_from(NUMERIC_FIELDS + ["name", "comments"])), draw(values))
    if kind is C.SetV05:
        return C.SetV05(db, idx, draw(values), draw(st.booleans()))
    if kind is C.SetF05:
        return C.SetF05(db, idx, draw(values), draw(st.sampled_from(vm_core.fibertypes.F05_SCALES)))
    if kind is C.SetGeneralParameter:
        return C.SetGeneralParameter(db, draw(st.sampled_from(GENERAL_NUMERIC)), draw(values))
    if kind is C.SetSarcomereLength:
        return C.SetSarcomereLength(db, draw(values), draw(st.booleans()))
    if kind is C.SetDatabaseComment:
        return C.SetDatabaseComment(db, draw(comments))
    if kind is C.AddFiberType:
        return C.AddFiberType(db, idx if n else None)
    if kind is C.RemoveFiberType:
        return C.RemoveFiberType(db, idx)
    if kind is C.MoveFiberType:
        return C.MoveFiberType(db, idx, draw(st.integers(0, n - 1)))
    src = shipped.open_untitled(shipped.FELINE)[draw(st.integers(0, 2))]
    return C.PasteFiberType(db, src, draw(st.sampled_from([None, idx])),
                            draw(st.sampled_from([None, 2.2, 2.7])))




def muscle_command(draw, mdb):
    n = len(mdb.muscles)
    i = draw(st.integers(0, max(n - 1, 0)))
    cols = mdb.columns()
    ft = draw(st.sampled_from(cols))
    kind = draw(st.sampled_from(C.MUSCLE_COMMANDS))
    if n == 0 and kind not in (C.AddMuscle, C.SetRecruitment, C.SetOutputs, C.SetDatabaseComment,
                               C.ChangeFiberTypeDatabase):
        kind = C.AddMuscle
    if kind is C.SetMuscleField:
        return C.SetMuscleField(mdb, i, draw(st.sampled_from(["name", "mass", "L0", "L0T", "Lpath", "Ur"])),
                                draw(values))
    if kind is C.SetAllocation:
        return C.SetAllocation(mdb, i, ft, draw(st.one_of(st.floats(0, 1), values)),
                               draw(st.sampled_from([None, 0, 1, 3, 7, 2.5])))
    if kind is C.SetUnit:
        return C.SetUnit(mdb, i, ft, draw(st.integers(0, 4)), draw(st.one_of(st.floats(0, 0.5), values)))
    if kind is C.ApplyMethod:
        return C.ApplyMethod(mdb, [i], draw(st.lists(st.sampled_from(cols), min_size=1, unique=True)),
                             draw(st.sampled_from(["default", "equal", "geometric"])), draw(st.floats(-0.9, 1)))
    if kind is C.AddMuscle:
        return C.AddMuscle(mdb, mdb.muscles[i] if n and draw(st.booleans()) else None)
    if kind is C.RemoveMuscles:
        return C.RemoveMuscles(mdb, [i])
    if kind is C.MoveMuscle:
        return C.MoveMuscle(mdb, i, draw(st.integers(0, n - 1)))
    if kind is C.PasteMuscles:
        return C.PasteMuscles(mdb, [mdb.muscles[i]], draw(st.sampled_from([None, 0])))
    if kind is C.ChangeFiberTypeDatabase:
        new = shipped.open_untitled(draw(st.sampled_from([shipped.FELINE, shipped.HUMAN])))
        return C.ChangeFiberTypeDatabase(mdb, new, {}, "other.json")
    if kind is C.SetRecruitment:
        return C.SetRecruitment(mdb, draw(st.sampled_from(list(vm_core.muscles.RECRUITMENT))))
    if kind is C.SetOutputs:
        return C.SetOutputs(mdb, draw(st.lists(st.sampled_from(list(vm_core.muscles.OUTPUTS)), unique=True)))
    if kind is C.RescaleFractions:
        return C.RescaleFractions(mdb, i)
    if kind is C.RescaleUnits:
        return C.RescaleUnits(mdb, i, ft)
    return C.SetDatabaseComment(mdb, draw(comments))


def _state(db):
    memo = {id(db.fiber_type_db): db.fiber_type_db} if hasattr(db, "fiber_type_db") else {}
    return copy.deepcopy(db.get_state(), memo)


def _comparable(state):
    s = dict(state)
    s.pop("fiber_type_db", None)
    return s


def _run_sequence(data, db, make):
    stack = C.CommandStack()
    start = _state(db)
    for _ in range(data.draw(st.integers(1, 25))):
        before = _state(db)
        cmd = make(data.draw, db)
        try:
            stack.push(cmd)
        except (ValidationError, MappingError, KeyError, IndexError, ValueError):
            assert _comparable(_state(db)) == _comparable(before)  # a refused edit changes nothing
    end = _state(db)
    while stack.undo():
        pass
    assert _comparable(_state(db)) == _comparable(start)
    if hasattr(db, "fiber_type_db"):
        assert db.fiber_type_db is start["fiber_type_db"]
    while stack.redo():
        pass
    assert _comparable(_state(db)) == _comparable(end)


@SETTINGS
@given(data=st.data())
def test_fiber_type_command_sequences_undo_exactly(data):
    _run_sequence(data, shipped.open_untitled(shipped.FELINE), fiber_command)


@SETTINGS
@given(data=st.data())
def test_muscle_command_sequences_undo_exactly(data):
    _run_sequence(data, shipped.open_untitled(shipped.SAMPLE_MUSCLES), muscle_command)


def test_every_command_class_is_exercised():
    assert len(C.FIBER_TYPE_COMMANDS) == 10 and len(C.MUSCLE_COMMANDS) == 14


def test_labels_read_like_sentences():
    mdb = shipped.open_untitled(shipped.SAMPLE_MUSCLES)
    cmd = C.SetMuscleField(mdb, 0, "L0", 13)
    assert cmd.label == "Set Fascicle L0 of Brachialis to 13 cm"
    db = shipped.open_untitled(shipped.FELINE)
    assert C.SetF05(db, 1, 25).label == "Set f0.5 of S to 25 pps, rescaling Tf1..Tf4"
