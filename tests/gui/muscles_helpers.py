"""Helpers of the vm-muscles GUI tests: a window with scripted prompts, and
editing a table cell the way a person does (open the editor, type, Enter)."""
from __future__ import annotations

from PySide6.QtCore import Qt
from PySide6.QtWidgets import QApplication, QLineEdit

from vm_gui.common.prompts import ScriptedPrompts


class FakeLauncher:
    def __init__(self):
        self.launched = []

    def __call__(self, argv):
        self.launched.append(list(argv))


def make_window(qtbot, mdb=None, answers=None, compute=None):
    from vm_gui.muscles.window import MusclesWindow
    prompts = ScriptedPrompts(answers)
    launcher = FakeLauncher()
    w = MusclesWindow(mdb, prompts=prompts, launcher=launcher)
    if compute is not None:
        w.preview.compute_fn = compute
    qtbot.addWidget(w, before_close_func=lambda w: w.undo_stack.setClean())
    w.resize(1300, 850)
    w.show()
    qtbot.waitExposed(w)
    return w


def close_window(w):
    w.undo_stack.setClean()
    w.close()


def edit_cell(qtbot, view, row, column, text):
    """Double-click-free edit: current cell, F2-like edit, type, Enter."""
    idx = view.model().index(row, column)
    view.scrollTo(idx)
    view.setCurrentIndex(idx)
    view.edit(idx)
    editors = [e for e in view.findChildren(QLineEdit) if e.isVisible()]
    assert editors, "no cell editor opened"
    ed = editors[-1]
    ed.selectAll()
    qtbot.keyClick(ed, Qt.Key_Backspace)
    if text:
        qtbot.keyClicks(ed, text)
    qtbot.keyClick(ed, Qt.Key_Return)
    QApplication.processEvents()  # Qt 6 commits the editor's data through a queued call


def column(w, key):
    return w.model.column_of(key)


def cell(w, row, key):
    return w.model.data(w.model.index(row, column(w, key)))
