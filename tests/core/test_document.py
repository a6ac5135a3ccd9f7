"""vm_core.document: one notification per edit, undo and redo, naming the
object (the same object across undo and redo), the fields, additions,
removals and moves; a refused edit notifies nobody and changes nothing."""
from __future__ import annotations

import pytest

from vm_core import commands as C
from vm_core import shipped
from vm_core.document import Document
from vm_core.errors import VMError


@pytest.fixture
def doc():
    d = Document(shipped.open_untitled(shipped.SAMPLE_MUSCLES))
    d.seen = []
    d.subscribe(d.seen.append)
    return d


def test_field_edit_names_the_muscle_object_and_field(doc):
    soleus = doc.db["Soleus"]
    doc.execute(C.SetMuscleField(doc.db, doc.db.index("Soleus"), "Lpath", 40))
    (changes,) = doc.seen
    assert [(c.kind, c.obj is soleus, c.fields) for c in changes] == [("changed", True, ("Lpath",))]
    doc.undo()
    assert doc.db["Soleus"] is soleus and soleus.Lpath != 40
    assert [(c.kind, c.obj is soleus, c.fields) for c in doc.seen[-1]] == [("changed", True, ("Lpath",))]
    doc.redo()
    assert soleus.Lpath == 40 and doc.db.muscles[doc.db.index("Soleus")] is soleus


def test_objects_keep_their_identity_through_delete_undo_and_move(doc):
    objs = list(doc.db.muscles)
    doc.execute(C.RemoveMuscles(doc.db, [0, 1]))
    assert [c.kind for c in doc.seen[-1]] == ["removed", "removed"]
    assert doc.seen[-1][0].obj is objs[0]
    doc.undo()
    assert all(a is b for a, b in zip(doc.db.muscles, objs))
    assert {c.kind for c in doc.seen[-1]} == {"added"}
    doc.execute(C.MoveMuscle(doc.db, 0, 3))
    moved = {c.obj.name: (c.old_index, c.index) for c in doc.seen[-1] if c.kind == "moved"}
    assert moved[objs[0].name] == (0, 3)
    assert doc.index_of(objs[0]) == 3
    doc.undo()
    doc.redo()
    assert doc.index_of(objs[0]) == 3 and doc.db.muscles[3] is objs[0]


def test_refused_edit_notifies_nobody_and_keeps_the_objects(doc):
    objs = list(doc.db.muscles)
    with pytest.raises(VMError):
        doc.execute(C.SetMuscleField(doc.db, 0, "mass", "-3"))
    assert doc.seen == []
    assert all(a is b for a, b in zip(doc.db.muscles, objs))
    assert not doc.can_undo()


def test_database_wide_changes_and_replace(doc):
    doc.execute(C.SetRecruitment(doc.db, "natural-continuous"))
    assert [(c.kind, c.fields) for c in doc.seen[-1]] == [("database", ("recruitment",))]
    doc.replace(shipped.open_untitled(shipped.SAMPLE_MUSCLES))
    assert [c.kind for c in doc.seen[-1]] == ["reset"] and not doc.can_undo()


def test_fiber_type_document_follows_fiber_types():
    d = Document(shipped.open_untitled(shipped.FELINE))
    seen = []
    d.subscribe(seen.append)
    ft = d.db.fiber_types[1]
    d.execute(C.SetV05(d.db, 1, 2.0))
    (changes,) = seen
    fields = {f for c in changes if c.obj is ft for f in c.fields}
    assert {"v05", "Vmax", "bV"} <= fields
    d.execute(C.RemoveFiberType(d.db, 0))
    d.undo()
    d.undo()
    assert d.db.fiber_types[1] is ft and d.index_of(ft) == 1
