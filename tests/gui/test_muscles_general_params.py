"""vm-muscles: the specific tension and the tendon coefficients edited from
the Muscles menu, written to the fiber-type database (issue 11, item 15)."""
from __future__ import annotations

import json
from pathlib import Path

import pytest
from PySide6.QtCore import Qt
from PySide6.QtGui import QAction
from PySide6.QtWidgets import QApplication

import vm_core
from vm_core import shipped

from vm_gui.muscles.params import FiberTypeParamsDialog

from .muscles_helpers import cell, make_window


def open_from_menu(w, attr):
    a = w.findChild(QAction, f"action_general_{attr}")
    assert a is not None and a.isEnabled()
    a.trigger()
    QApplication.processEvents()
    shown = [d for d in w.secondary_windows if isinstance(d, FiberTypeParamsDialog) and d.isVisible()]
    assert len(shown) == 1, shown
    (d,) = shown
    return d


def form_label(d, attr):
    """The text of the form label beside *attr*'s field (without its colon)."""
    from PySide6.QtWidgets import QFormLayout
    form = d.findChild(QFormLayout)
    for r in range(form.rowCount()):
        field = form.itemAt(r, QFormLayout.FieldRole)
        lay = field.layout() if field is not None else None
        if lay is not None and any(lay.itemAt(k).widget() is d.edits[attr] for k in range(lay.count())):
            return form.itemAt(r, QFormLayout.LabelRole).widget().text().rstrip(":")
    raise AssertionError(f"no form row holds {attr}")


def type_value(qtbot, d, attr, text):
    e = d.edits[attr]
    e.selectAll()
    qtbot.keyClick(e, Qt.Key_Backspace)
    qtbot.keyClicks(e, text)


def test_specific_tension_of_a_shipped_database_is_saved_as_a_copy(qtbot, tmp_path):
    w = make_window(qtbot, compute=lambda job: {"curves": [], "extra": [], "notes": []})
    shipped_file = w.mdb.fiber_type_db.path
    assert shipped.is_shipped(shipped_file)
    before = Path(shipped_file).read_bytes()
    row = w.mdb.index("Brachialis")
    f0 = w.mdb.derived(row).f0
    d = open_from_menu(w, "specific_tension")
    assert d.focusWidget() is d.edits["specific_tension"]
    type_value(qtbot, d, "specific_tension", "40")
    dest = tmp_path / "my_fiber_types.json"
    w.prompts.add(str(dest))
    qtbot.mouseClick(d.write_button, Qt.LeftButton)
    assert w.prompts.asked[-1][0] == "save_file"
    # the copy holds the new value, the installed file is untouched
    assert json.loads(dest.read_text())["general"]["specific_tension"] == 40
    assert Path(shipped_file).read_bytes() == before
    assert w.mdb.fiber_type_db.path == str(dest)
    assert w.mdb.derived(row).f0 == pytest.approx(f0 * 40 / 31.8)
    assert cell(w, row, "f0") == f"{w.mdb.derived(row).f0:.4g}"
    assert w.isWindowModified()                      # the muscle database now names another file
    # one undoable step, and our own write is not reloaded as an outside change
    qtbot.wait(400)
    assert w.undo_stack.count() == 1 and "Specific tension 40" in w.undo_stack.text(0)
    w.undo_stack.undo()
    assert w.mdb.derived(row).f0 == pytest.approx(f0)
    w.undo_stack.redo()
    # a database of the user's own is written in place, without asking
    d = open_from_menu(w, "cT")
    for attr, text in (("cT", "25"), ("kT", "0.005"), ("LrT", "0.97")):
        type_value(qtbot, d, attr, text)
    asked = len(w.prompts.asked)
    qtbot.mouseClick(d.write_button, Qt.LeftButton)
    assert len(w.prompts.asked) == asked
    g = vm_core.load(str(dest)).general
    assert (g.cT, g.kT, g.LrT, g.specific_tension) == (25, 0.005, 0.97, 40)
    assert w.mdb.general.kT == 0.005


@pytest.mark.parametrize("attr, text", [("specific_tension", "-3"), ("kT", "0"), ("cT", "abc")])
def test_a_refused_value_writes_nothing(qtbot, attr, text):
    w = make_window(qtbot, compute=lambda job: {"curves": [], "extra": [], "notes": []})
    old = w.mdb.general.specific_tension, w.mdb.general.kT, w.mdb.general.cT
    d = open_from_menu(w, "specific_tension")
    type_value(qtbot, d, attr, text)
    qtbot.mouseClick(d.write_button, Qt.LeftButton)
    kind, title, message = w.prompts.messages[-1]
    # the field is named as the window's form labels it, not by the core's attribute
    label = form_label(d, attr)
    assert kind == "error" and f"{label} = '{text}'" in message and f"{attr} =" not in message
    assert w.prompts.asked == []                     # no file was asked for
    assert (w.mdb.general.specific_tension, w.mdb.general.kT, w.mdb.general.cT) == old
    assert w.undo_stack.count() == 0


def test_the_parameter_strip_opens_the_editor(qtbot):
    w = make_window(qtbot, compute=lambda job: {"curves": [], "extra": [], "notes": []})
    qtbot.mouseClick(w.params.edit_button, Qt.LeftButton)
    (d,) = [d for d in w.secondary_windows if isinstance(d, FiberTypeParamsDialog)]
    assert d.isVisible() and d.focusWidget() is d.edits["specific_tension"]
    qtbot.mouseClick(w.params.edit_button, Qt.LeftButton)            # the open one, not a second
    assert len([d for d in w.secondary_windows if isinstance(d, FiberTypeParamsDialog)]) == 1
    d.close()
