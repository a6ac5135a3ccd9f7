"""Fixtures and helpers of the vm-fibertypes GUI tests."""
from __future__ import annotations

import pytest
from PySide6.QtCore import Qt
from PySide6.QtWidgets import QApplication

from vm_core import shipped
from vm_gui.common.prompts import ScriptedPrompts
from vm_gui.fibertypes.window import FiberTypesWindow


@pytest.fixture
def make_window(qtbot):
    """make_window(db=None, answers=()) -> a shown FiberTypesWindow with ScriptedPrompts."""
    made = []

    def make(db=None, answers=()):
        w = FiberTypesWindow(db if db is not None else shipped.open_untitled(shipped.FELINE),
                             prompts=ScriptedPrompts(list(answers)))
        w.show()
        qtbot.waitExposed(w)
        made.append(w)
        return w

    yield make
    for w in made:
        # nothing may ask at teardown: mark everything saved, drop leftover answers
        w.undo_stack.setClean()
        w.prompts.answers.clear()
        w.close()
        w.deleteLater()
    QApplication.processEvents()


@pytest.fixture
def window(make_window):
    return make_window()


def cell(w, attr, col):
    return w.model.index(w.model.row_of(attr), col)


def type_into(qtbot, view, index, text, key=Qt.Key_Return):
    """Open the editor of *index* in *view*, replace its text, finish with *key*."""
    view.setFocus()
    view.setCurrentIndex(index)
    view.edit(index)
    editor = view.indexWidget(index)
    assert editor is not None, "no editor opened"
    if hasattr(editor, "selectAll"):
        editor.selectAll()
    if text:
        qtbot.keyClicks(editor, text)
    else:
        qtbot.keyClick(editor, Qt.Key_Delete)
    if key is not None:
        qtbot.keyClick(editor, key)
        # the delegate commits through a queued call: let it run
        QApplication.processEvents()
        QApplication.processEvents()
    return editor


def edit_cell(qtbot, w, attr, col, text, key=Qt.Key_Return):
    return type_into(qtbot, w.table, cell(w, attr, col), text, key)


def trigger(w, object_name):
    """Trigger the menu action called *object_name* of window *w*."""
    from PySide6.QtGui import QAction
    a = w.findChild(QAction, object_name)
    assert a is not None, f"no action {object_name}"
    assert a.isEnabled(), f"{object_name} is disabled"
    a.trigger()
    QApplication.processEvents()
    return a


def status(w) -> str:
    return w.statusBar().currentMessage()
