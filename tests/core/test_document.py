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


def test_rules_the_apps_only_show():
    """The V0.5 sign rule and whether to ask, the sarcomere question, the
    fiber types an Apportion applies to: core rules (the apps show them)."""
    from vm_core.fibertypes import plan_edit, plan_sarcomere_length
    db = shipped.open_untitled(shipped.FELINE)
    ft = db.fiber_types[0]
    p = plan_edit(ft, "v05", str(-ft.v05))            # the positive entry of the stored value
    assert p.value == ft.v05 and not p.changed and not p.ask
    p = plan_edit(ft, "v05", 2)
    assert p.value == -2 and p.changed and p.ask
    assert plan_edit(ft, "f05", ft.f05).changed is False
    assert plan_sarcomere_length(db, 2.4).changed is (db.general.sarcomere_length != 2.4)
    mdb = shipped.open_untitled(shipped.SAMPLE_MUSCLES)
    i = mdb.index("Soleus")
    assert mdb.fiber_types_to_apportion([i]) == ["SS", "S", "F"]
    assert mdb.fiber_types_to_apportion([0]) == ["S", "F"]
    assert mdb.fiber_types_to_apportion([0], ["F"]) == ["F"]


def test_save_choice_as_a_command_is_undoable():
    mdb = shipped.open_untitled(shipped.SAMPLE_MUSCLES)
    mdb.muscles[0].alloc["S"].fraction = 0.7
    doc = Document(mdb)
    (iss,) = [x for x in mdb.save_issues([0]) if x.kind == "fractions"]
    cmd = doc.execute(C.ApplySaveChoice(mdb, iss, "rescale"))
    assert cmd.go_on and sum(a.fraction for a in mdb.muscles[0].alloc.values()) == pytest.approx(1)
    doc.undo()
    assert mdb.muscles[0].alloc["S"].fraction == 0.7
