"""vm-fibertypes: coefficients and general-parameter windows, curves, help,
the whole menu bar, and the --screenshot option."""
from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest
from PySide6.QtCore import Qt
from PySide6.QtGui import QAction, QImage
from PySide6.QtWidgets import QApplication, QMenu

import vm_core
from vm_core import curves, shipped
from vm_gui.common.prompts import ScriptedPrompts
from vm_gui.fibertypes.models import REFUSED_BRUSH

from .fibertypes_fixtures import cell, edit_cell, make_window, status, trigger, type_into, window  # noqa: F401

FELINE = shipped.open_untitled(shipped.FELINE)


def coef_index(cw, attr):
    return cw.model.index(cw.model.row_of(attr), cw.model.VALUE)


# ---------------------------------------------------------------- coefficients window
def test_coefficients_window_edits_and_navigation(qtbot, window):
    w = window
    w.table.setCurrentIndex(cell(w, "name", 1))
    trigger(w, "action_edit_coefficients")
    cw = w.coefficients_window
    assert cw.isVisible() and cw.windowTitle().startswith("Coefficients of S")
    groups = {cw.model.index(r, 0).data() for r in range(cw.model.rowCount())}
    assert groups == {"Force-length", "Force-velocity", "Activation-frequency", "Effective length",
                      "Rise and fall", "Sag", "Yield", "Energy constants"}
    assert cw.model.index(cw.model.row_of("Tf1"), 3).data() == "ms"
    assert "ms" in coef_index(cw, "Tf1").data(Qt.ToolTipRole)
    # Vmax changes V0.5 (derived), shown in the main table at once
    type_into(qtbot, cw.table, coef_index(cw, "Vmax"), "-12")
    ft = w.db["S"]
    assert ft.Vmax == -12 and ft.v05 == pytest.approx(-12 / (ft.cV0 + ft.cV1 + 2))
    assert cell(w, "v05", 1).data() == f"{ft.v05:.6g}"
    assert "can build a model" in cw.model_check.text()
    type_into(qtbot, cw.table, coef_index(cw, "TL"), "0")          # allowed at entry, not for a model
    assert w.db["S"].TL == 0 and "TL" in cw.model_check.text()
    assert "TL" in w.model.headerData(1, Qt.Horizontal, Qt.ToolTipRole)
    w.undo_stack.undo()
    # a bad entry is refused and marked
    type_into(qtbot, cw.table, coef_index(cw, "FL_beta"), "x")
    assert ft.FL_beta == FELINE["S"].FL_beta and coef_index(cw, "FL_beta").data(Qt.BackgroundRole) == REFUSED_BRUSH
    assert "FL_beta" in status(w)
    # previous / next
    qtbot.mouseClick(cw.next_button, Qt.LeftButton)
    assert cw.model.fiber_index == 2 and coef_index(cw, "Tf1").data() == f"{FELINE['F'].Tf1:.6g}"
    assert not cw.next_button.isEnabled()
    qtbot.mouseClick(cw.prev_button, Qt.LeftButton)
    qtbot.mouseClick(cw.prev_button, Qt.LeftButton)
    assert cw.model.fiber_index == 0 and cw.fiber_combo.currentText() == "1: SS"
    # undo from the main window reaches the coefficients window too
    cw.show_fiber(1)
    trigger(w, "action_undo")
    assert coef_index(cw, "Vmax").data() == f"{FELINE['S'].Vmax:.6g}"
    qtbot.mouseClick(cw.help_button, Qt.LeftButton)
    assert w.help_windows["coefficients"].isVisible()
    qtbot.mouseClick(cw.back_button, Qt.LeftButton)
    assert not cw.isVisible()


def test_coefficient_edit_redraws_curves(qtbot, window):
    w = window
    trigger(w, "action_edit_coefficients")
    cw = w.coefficients_window
    before = w.curves.curve("fl", "SS")[1].copy()
    type_into(qtbot, cw.table, coef_index(cw, "FL_omega"), "0.5")
    after = w.curves.curve("fl", "SS")[1]
    L = w.curves.curve("fl", "SS")[0]
    assert not np.allclose(before, after)
    np.testing.assert_allclose(after, curves.force_length(w.db["SS"], L))


def test_general_parameters_window(qtbot, window):
    w = window
    trigger(w, "action_general_parameters")
    gw = w.general_window
    assert gw.isVisible()
    m = gw.model
    assert m.index(m.row_of("specific_tension"), 2).data() == "N/cm^2"
    assert m.index(m.row_of("specific_tension"), 3).data() == "31.8"
    assert m.index(m.row_of("k2"), 3).data() == "-18.7"
    type_into(qtbot, gw.table, m.index(m.row_of("specific_tension"), 1), "25")
    assert w.db.general.specific_tension == 25
    type_into(qtbot, gw.table, m.index(m.row_of("k1"), 1), "0")
    assert w.db.general.k1 == FELINE.general.k1 and "k1" in status(w)
    assert m.index(m.row_of("k1"), 1).data(Qt.BackgroundRole) == REFUSED_BRUSH
    before = w.curves.curve("tendon", "SE")[1].copy()
    type_into(qtbot, gw.table, m.index(m.row_of("cT"), 1), "30")
    assert not np.allclose(before, w.curves.curve("tendon", "SE")[1])
    m.setData(m.index(m.row_of("comments"), 1), "my cats")
    assert w.db.general.comments == "my cats"
    assert w.undo_stack.count() == 3
    trigger(w, "action_undo")
    assert w.db.general.comments == FELINE.general.comments
    qtbot.mouseClick(gw.help_button, Qt.LeftButton)
    assert "LrT" in w.help_windows["general"].browser.toPlainText()
    qtbot.mouseClick(gw.back_button, Qt.LeftButton)
    assert not gw.isVisible()


# ---------------------------------------------------------------- curves
def test_curves_follow_selection_and_controls(qtbot, window):
    w = window
    w.curves.set_mode("selected")
    qtbot.mouseClick(w.table.horizontalHeader().viewport(), Qt.LeftButton,
                     pos=w.table.horizontalHeader().viewport().rect().topLeft()
                     + type(w.table.horizontalHeader().viewport().rect().topLeft())(
                         w.table.columnViewportPosition(1) + 10, 5))
    assert w.selected_columns() == [1]
    assert [n for n, *_ in w.curves.curves() if n.startswith("fl:")] == ["fl: S"]
    w.table.clearSelection()
    assert len([n for n, *_ in w.curves.curves() if n.startswith("fl:")]) == 3
    y1 = w.curves.curve("af", "Af S")[1].copy()
    w.curves.af_length.setValue(1.2)
    x, y2 = w.curves.curve("af", "Af S")
    np.testing.assert_allclose(y2, curves.activation_frequency_pps(w.db["S"], x, 1.2))
    assert not np.allclose(y1, y2)
    w.curves.lmax.setValue(1.3)
    x, y = w.curves.curve("passive", "PE1 (Lmax 1.3)")
    np.testing.assert_allclose(y, curves.passive_pe1(w.db.general, x, Lmax=1.3))


@pytest.mark.parametrize("ext", [".png", ".svg", ".csv"])
def test_export_curves(window, tmp_path, ext):
    w = window
    target = tmp_path / f"curves{ext}"
    w.prompts.add(str(target))
    trigger(w, "action_export_curves")
    assert target.is_file() and target.stat().st_size > 100
    if ext == ".png":
        assert not QImage(str(target)).isNull()
    elif ext == ".svg":
        assert "<svg" in target.read_text()
    else:
        header = target.read_text().splitlines()[0]
        assert "fl: SS x" in header and "tendon: SE y" in header


# ---------------------------------------------------------------- help
def test_help_pages(window):
    w = window
    trigger(w, "action_help_on_this_window")
    html = w.help_windows["main"].browser.toPlainText()
    for word in ("Recruitment rank", "V0.5", "f0.5", "Fmin", "Fmax", "sarcomere", "blank"):
        assert word in html
    trigger(w, "action_help_coefficients")
    text = w.help_windows["coefficients"].browser.toPlainText()
    assert "FL_omega" in text and "Tf4" in text and "ch3" in text
    trigger(w, "action_help_general")
    text = w.help_windows["general"].browser.toPlainText()
    assert "Specific" in text or "specific" in text
    assert "31.8" in text and "LrT" in text
    trigger(w, "action_equations")
    text = w.help_windows["equations"].browser.toPlainText()
    assert "Force-length" in text and "Tendon" in text and "Yield" in text
    trigger(w, "action_about")
    assert w.prompts.messages[-1][0] == "info"


# ---------------------------------------------------------------- recent files
def test_open_recent(window, tmp_path):
    w = window
    p = tmp_path / "recent.json"
    FELINE.save(p)
    w.recent.add(str(p))
    w.fill_recent()
    acts = [a for a in w.recent_menu.actions() if a.objectName() == "action_recent_file"]
    assert acts[0].text() == str(p)
    acts[0].trigger()
    assert w.db.path == str(p) and w.windowTitle().startswith("recent.json")
    trigger(w, "action_clear_recent")
    assert w.recent.paths() == []


def test_keyboard_shortcuts_undo_redo(qtbot, window):
    w = window
    edit_cell(qtbot, w, "fmax", 1, "4")
    w.table.setFocus()
    w.activateWindow()
    qtbot.keyClick(w.table, Qt.Key_Z, Qt.ControlModifier)
    assert w.db["S"].fmax == 2
    qtbot.keyClick(w.table, Qt.Key_Z, Qt.ControlModifier | Qt.ShiftModifier)
    assert w.db["S"].fmax == 4
    shortcuts = {a.objectName(): a.shortcut().toString() for a in w.findChildren(QAction)
                 if a.objectName().startswith("action_")}
    for name in ("action_new", "action_open", "action_save", "action_save_as", "action_close", "action_quit",
                 "action_undo", "action_redo", "action_copy", "action_cut", "action_paste", "action_import",
                 "action_add_fiber_type", "action_delete_fiber_type", "action_edit_coefficients",
                 "action_general_parameters", "action_help_on_this_window"):
        assert shortcuts[name], name


# ---------------------------------------------------------------- the whole menu bar
class AnswerEverything(ScriptedPrompts):
    """Answers any question sensibly, recording it."""

    def __init__(self, tmp_path, open_path):
        super().__init__()
        self.tmp, self.open_path = tmp_path, open_path

    def question(self, title, text, default=True):
        self.asked.append(("question", title, text))
        return default

    def item(self, title, label, items, current=0):
        self.asked.append(("item", title, label))
        return items[-1] if title == "New database" else items[0]

    def text(self, title, label, default=""):
        self.asked.append(("text", title, label))
        return "x"

    def open_file(self, title, filters="", folder=""):
        self.asked.append(("open_file", title, ""))
        return self.open_path

    def save_file(self, title, filters="", suggested=""):
        self.asked.append(("save_file", title, suggested))
        ext = ".png" if "PNG" in filters else ".json"
        return str(self.tmp / f"out{len(self.asked)}{ext}")

    def unsaved_changes(self, name):
        self.asked.append(("unsaved_changes", "", name))
        return "discard"


def _all_actions(menu: QMenu):
    menu.aboutToShow.emit()         # fills dynamic menus (Open Recent)
    for a in menu.actions():
        if a.menu() is not None:
            yield from _all_actions(a.menu())
        elif not a.isSeparator():
            yield a


def test_menu_walk_triggers_every_action(qtbot, make_window, tmp_path, reference_dir):
    w = make_window()
    w.prompts = AnswerEverything(tmp_path, str(reference_dir / "feline_fiber_types.mat"))
    FELINE.save(tmp_path / "r.json")
    w.recent.add(str(tmp_path / "r.json"))
    menus = [a.menu() for a in w.menuBar().actions()]
    assert [m.title().replace("&", "") for m in menus] == ["File", "Edit", "Fibers", "Help"]
    actions = [a for m in menus for a in _all_actions(m)]
    last = [a for a in actions if a.objectName() in ("action_close", "action_quit")]
    actions = [a for a in actions if a not in last]
    triggered = []
    for a in actions:
        if a.objectName() == "" and not a.isEnabled():
            continue                                    # the "(no recent files)" placeholder
        if a.objectName() == "action_undo" and not a.isEnabled():
            w.edit_fiber_field(0, "fmax", 3.0)
        if a.objectName() == "action_redo" and not a.isEnabled():
            w.edit_fiber_field(0, "fmax", 3.5)
            w.undo_stack.undo()
        assert a.isEnabled(), a.text()
        text = a.text()
        w.statusBar().clearMessage()
        before = (len(w.prompts.asked), len(w.prompts.messages), w.undo_stack.index(), w.undo_stack.count(),
                  sum(x.isVisible() for x in QApplication.topLevelWidgets()), w.windowTitle())
        a.trigger()
        QApplication.processEvents()
        after = (len(w.prompts.asked), len(w.prompts.messages), w.undo_stack.index(), w.undo_stack.count(),
                 sum(x.isVisible() for x in QApplication.topLevelWidgets()), w.windowTitle())
        assert before != after or status(w), f"{text} did nothing visible"
        triggered.append(text)
    assert len(triggered) >= 24
    # Close closes the database (an untitled one remains, as in vm-muscles); Quit closes the window
    close, quit_ = sorted(last, key=lambda a: a.objectName())
    w.edit_fiber_field(0, "fmax", 3.0)
    w.undo_stack.setClean()
    close.trigger()
    QApplication.processEvents()
    assert w.isVisible() and w.db.path is None and w.undo_stack.count() == 0
    quit_.trigger()
    QApplication.processEvents()
    assert not w.isVisible()


# ---------------------------------------------------------------- --screenshot
def test_screenshot_option(tmp_path, reference_dir):
    png = tmp_path / "shot.png"
    env = dict(os.environ, QT_QPA_PLATFORM="offscreen")
    r = subprocess.run([sys.executable, "-m", "vm_gui.fibertypes.app", str(reference_dir / "human_fiber_types.mat"),
                        "--screenshot", str(png)], env=env, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    img = QImage(str(png))
    assert img.width() >= 1200 and img.height() >= 800
    # curves are drawn: the plot area holds many coloured (non-grey) pixels
    coloured = 0
    for x in range(img.width() // 2, img.width(), 7):
        for y in range(0, img.height(), 7):
            c = img.pixelColor(x, y)
            if max(c.red(), c.green(), c.blue()) - min(c.red(), c.green(), c.blue()) > 80:
                coloured += 1
    assert coloured > 50


def test_screenshot_of_missing_file_fails_cleanly(tmp_path):
    env = dict(os.environ, QT_QPA_PLATFORM="offscreen")
    r = subprocess.run([sys.executable, "-m", "vm_gui.fibertypes.app", str(tmp_path / "nope.json"),
                        "--screenshot", str(tmp_path / "x.png")], env=env, capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 1 and "nope.json" in r.stderr
