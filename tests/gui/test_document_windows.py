"""Both apps as document windows (issue 11): what is typed is committed before
any action, shortcuts work in secondary windows, views follow their object,
the toolbar fits, --fiber-types."""
from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest
from PySide6.QtCore import Qt
from PySide6.QtWidgets import QApplication

import vm_core
from vm_core import shipped
from vm_gui.common.prompts import ScriptedPrompts

from .fibertypes_fixtures import cell as ft_cell
from .fibertypes_fixtures import make_window as make_ft_window  # noqa: F401  (fixture)
from .fibertypes_fixtures import type_into
from .muscles_helpers import column, edit_cell, make_window


def _used_column(d) -> tuple[int, str]:
    """(column, fiber type) of the distribution window's first fiber type with units."""
    for j, ft in enumerate(d.fiber_types()):
        if d.muscle.allocation(ft).n_units:
            return j, ft
    raise AssertionError("no fiber type with units")


def _fake_compute(job):
    return {"curves": [], "extra": [], "notes": []}


@pytest.fixture
def win(qtbot):
    return make_window(qtbot, compute=_fake_compute)


def _activate(qtbot, w):
    w.show()
    w.activateWindow()
    w.raise_()
    qtbot.waitUntil(w.isActiveWindow, timeout=5000)


# -- 1: the open editor is committed before every action ---------------------------------
def test_fibertypes_ctrl_s_saves_the_cell_being_typed(qtbot, make_ft_window, tmp_path):
    w = make_ft_window()
    out = tmp_path / "ft.json"
    w.prompts.add(str(out))
    type_into(qtbot, w.table, ft_cell(w, "fmax", 0), "2.25", key=None)   # no Enter
    assert w.table.state() == w.table.State.EditingState
    w.act_save.trigger()
    assert w.db.fiber_types[0].fmax == 2.25
    saved = vm_core.load(out)
    assert saved.fiber_types[0].fmax == 2.25
    assert not w.is_modified()


def test_fibertypes_sarcomere_field_committed_before_save(qtbot, make_ft_window, tmp_path):
    w = make_ft_window()
    out = tmp_path / "ft.json"
    w.sarcomere_edit.setFocus()
    w.sarcomere_edit.selectAll()
    qtbot.keyClicks(w.sarcomere_edit, "2.5")          # typed, no Enter
    w.prompts.add(True, str(out))                     # rescale FL and PE2? yes; then where to save
    w.act_save.trigger()
    assert vm_core.load(out).general.sarcomere_length == 2.5


def test_fibertypes_close_with_a_cell_being_typed_asks(qtbot, make_ft_window):
    w = make_ft_window()
    type_into(qtbot, w.table, ft_cell(w, "fmin", 1), "0.4", key=None)
    w.prompts.add(None)                               # cancel the unsaved-changes question
    assert not w.close()
    assert w.prompts.asked[-1][0] == "unsaved_changes"
    assert w.db.fiber_types[1].fmin == 0.4


def test_muscles_save_and_export_commit_the_cell_being_typed(qtbot, win, tmp_path):
    idx = win.model.index(0, column(win, "mass"))
    win.table.setCurrentIndex(idx)
    win.table.edit(idx)
    ed = win.table.indexWidget(idx)
    ed.selectAll()
    qtbot.keyClicks(ed, "155")                        # no Enter
    out = tmp_path / "m.json"
    win.prompts.add(str(out))
    win.act_save.trigger()
    assert vm_core.load(out, fiber_types=win.mdb.fiber_type_db)["Brachialis"].mass == 155


# -- 2: shortcuts work in the secondary windows ------------------------------------------
def test_ctrl_z_and_ctrl_s_in_the_coefficients_window(qtbot, make_ft_window, tmp_path):
    w = make_ft_window()
    w.edit_coefficients(0)
    cw = w.coefficients_window
    type_into(qtbot, cw.table, cw.model.index(cw.model.row_of("Tf1"), cw.model.VALUE), "40")
    assert w.db.fiber_types[0].Tf1 == 40
    _activate(qtbot, cw)
    qtbot.keyClick(cw.table, Qt.Key_Z, Qt.ControlModifier)
    assert w.db.fiber_types[0].Tf1 != 40
    qtbot.keyClick(cw.table, Qt.Key_Y, Qt.ControlModifier)
    assert w.db.fiber_types[0].Tf1 == 40
    out = tmp_path / "saved.json"
    w.prompts.add(str(out))
    qtbot.keyClick(cw.table, Qt.Key_S, Qt.ControlModifier)
    assert out.exists() and not w.is_modified()
    qtbot.keyClick(cw.table, Qt.Key_Escape)           # Escape outside an editor keeps it open
    assert cw.isVisible()


def test_ctrl_z_in_the_general_parameters_window(qtbot, make_ft_window):
    w = make_ft_window()
    w.edit_general_parameters()
    gw = w.general_window
    before = w.db.general.cT
    type_into(qtbot, gw.table, gw.model.index(gw.model.row_of("cT"), gw.model.VALUE), "30")
    assert w.db.general.cT == 30
    _activate(qtbot, gw)
    qtbot.keyClick(gw.table, Qt.Key_Z, Qt.ControlModifier)
    assert w.db.general.cT == before


def test_f1_shows_the_active_windows_help(qtbot, make_ft_window):
    w = make_ft_window()
    w.edit_general_parameters()
    _activate(qtbot, w.general_window)
    qtbot.keyClick(w.general_window.table, Qt.Key_F1)
    assert "general" in w.help_windows and w.help_windows["general"].isVisible()
    assert "main" not in w.help_windows


def test_ctrl_z_in_the_distribution_window(qtbot, win):
    d = win.distribute(0)
    units = d.units
    j, ft = _used_column(d)
    edit_cell(qtbot, d.units_view, 0, j, "0.2")
    assert win.mdb.muscles[0].allocation(ft).units[0] == 0.2
    _activate(qtbot, d)
    qtbot.keyClick(d.units_view, Qt.Key_Z, Qt.ControlModifier)
    assert win.mdb.muscles[0].allocation(ft).units[0] != 0.2
    assert units.data(units.index(0, j)) != "0.2"


# -- 5: the distribution window follows its muscle; its buttons follow the stack ----------
def test_distribution_follows_its_muscle_when_rows_above_go(qtbot, win):
    d = win.distribute(2)
    assert "Biceps short head" in d.windowTitle()
    win.select_rows([0])
    win.act_delete.trigger()
    assert d.isVisible() and d.muscle is win.mdb["Biceps short head"]
    assert "Biceps short head" in d.windowTitle()
    win.table.setCurrentIndex(win.model.index(1, 0))          # Biceps short head, now row 2
    win.act_move_up.trigger()
    assert d.row == 0 and "Biceps short head" in d.windowTitle()
    j, ft = _used_column(d)
    edit_cell(qtbot, d.units_view, 0, j, "0.05")
    assert win.mdb["Biceps short head"].allocation(ft).units[0] == 0.05
    win.act_undo.trigger()
    win.act_undo.trigger()
    win.act_undo.trigger()                                     # the delete is undone too
    assert win.mdb.names()[2] == "Biceps short head" and d.row == 2
    assert d.muscle is win.mdb.muscles[2]
    # deleting its muscle closes it
    win.select_rows([2])
    win.act_delete.trigger()
    assert not d.isVisible()


def test_distribution_undo_redo_buttons_follow_the_stack(qtbot, win):
    d = win.distribute(0)
    assert not d.undo_button.isEnabled() and not d.redo_button.isEnabled()
    edit_cell(qtbot, win.table, 3, column(win, "mass"), "310")      # an edit in the main window
    assert d.undo_button.isEnabled() and "Soleus" in d.undo_button.toolTip()
    win.act_undo.trigger()
    assert not d.undo_button.isEnabled() and d.redo_button.isEnabled()
    d.redo_button.click()
    assert win.mdb["Soleus"].mass == 310 and not d.redo_button.isEnabled()


def test_distribution_edit_prints_no_qt_warning(qtbot, win):
    """The strict Qt log level fails this test on 'commitData called with an
    editor that does not belong to this view'."""
    d = win.distribute(0)
    j, ft = _used_column(d)
    edit_cell(qtbot, d.totals_view, j, 0, "0.6")
    edit_cell(qtbot, d.totals_view, j, 1, "4")
    assert win.mdb.muscles[0].allocation(ft).n_units == 4


# -- 10: the toolbar fits at 1024 px; Undo / Redo short, the command in the tooltip -------
def test_toolbar_short_undo_labels_and_nothing_in_the_overflow(qtbot, win):
    edit_cell(qtbot, win.table, 0, column(win, "L0T"), "5.75")
    from PySide6.QtWidgets import QToolBar, QToolButton
    tb = win.findChild(QToolBar, "main-toolbar")
    win.resize(1024, 768)
    QApplication.processEvents()
    undo_button = tb.widgetForAction(win.act_undo)
    assert isinstance(undo_button, QToolButton) and undo_button.text() == "Undo"
    assert "Tendon L0T of Brachialis" in win.act_undo.toolTip()
    assert win.act_redo.iconText() == "Redo"
    hidden = [a.iconText() for a in tb.actions() if not a.isSeparator() and not tb.widgetForAction(a).isVisible()]
    assert hidden == []


# -- 9: vm-muscles --fiber-types ------------------------------------------------------------
def test_vm_muscles_accepts_fiber_types(tmp_path):
    ft = tmp_path / "my_types.json"
    vm_core.load(shipped.path(shipped.HUMAN)).save(ft)
    mdb = vm_core.load(shipped.path(shipped.SAMPLE_MUSCLES))
    mdb.save(tmp_path / "m.json")
    d = json.loads((tmp_path / "m.json").read_text())
    d["fiber_type_file"] = "gone.json" if "fiber_type_file" in d else d.get("fiber_type_file")
    for k in list(d):
        if "fiber_type" in k and isinstance(d[k], str):
            d[k] = str(tmp_path / "gone.json")
    (tmp_path / "m.json").write_text(json.dumps(d))
    env = dict(os.environ, QT_QPA_PLATFORM="offscreen",
               PYTHONPATH=os.pathsep.join([str(os.path.dirname(os.path.dirname(vm_core.__file__)))]))
    png = tmp_path / "shot.png"
    r = subprocess.run([sys.executable, "-m", "vm_gui.muscles.app", str(tmp_path / "m.json"),
                        "--fiber-types", str(ft), "--screenshot", str(png)],
                       env=env, capture_output=True, text=True, timeout=180)
    assert r.returncode == 0, r.stderr
    assert png.stat().st_size > 1000


def test_open_path_with_fiber_types_uses_them(qtbot, win, tmp_path):
    ft = tmp_path / "my_types.json"
    vm_core.load(shipped.path(shipped.HUMAN)).save(ft)
    assert win.open_path(shipped.path(shipped.SAMPLE_MUSCLES), fiber_types=str(ft))
    assert os.path.samefile(win.mdb.fiber_type_db.path, ft)
    assert win.new_on_fiber_types(str(ft)) and win.mdb.muscles == []


def test_coefficients_window_follows_its_fiber_type(qtbot, make_ft_window):
    w = make_ft_window()
    shown = w.db.fiber_types[1]
    w.edit_coefficients(1)
    cw = w.coefficients_window
    w.table.setCurrentIndex(w.model.index(0, 0))
    w.delete_fiber_type()                             # the column before it goes
    assert cw.model.fiber() is shown and shown.name in cw.windowTitle()
    type_into(qtbot, cw.table, cw.model.index(cw.model.row_of("Tf2"), cw.model.VALUE), "33")
    assert shown.Tf2 == 33 and w.db.fiber_types[0] is shown
    w.act_undo.trigger()
    w.act_undo.trigger()                              # the column is back: still the same type shown
    assert w.db.fiber_types[1] is shown and cw.model.fiber() is shown
    assert cw.fiber_combo.currentIndex() == 1
