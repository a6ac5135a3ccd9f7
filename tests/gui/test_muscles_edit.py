"""vm-muscles: apportioning from the menu, the distribution window, save
checks and their choices, fiber-type database change, clipboard, unsaved changes."""
from __future__ import annotations

import json

import pytest
from PySide6.QtCore import Qt

import vm_core
from vm_core import shipped
from vm_core.apportion import apportion_default

from .muscles_helpers import cell, column, edit_cell, make_window
from .test_muscles_window import fake_compute


@pytest.fixture
def win(qtbot):
    return make_window(qtbot, compute=fake_compute)


# -- apportioning ---------------------------------------------------------------
def test_apportion_default_from_menu(win):
    i = win.mdb.index("Flexor digitorum (manual)")
    assert win.mdb.muscles[i].alloc["S"].method == "manual"
    win.select_rows([i])
    win.act_ap_default.trigger()
    for ft in ("S", "F"):
        a = win.mdb.muscles[i].alloc[ft]
        assert a.method == "default"
        assert a.units == pytest.approx(apportion_default(a.fraction, a.n_units, win.mdb.rank(ft)))


def test_apportion_geometric_asks_for_increase(win):
    win.select_rows([0])
    win.prompts.add("0.5")
    win.act_ap_geometric.trigger()
    a = win.mdb.muscles[0].alloc["F"]
    assert a.method == "geometric" and a.g == 0.5
    assert a.units[1] / a.units[0] == pytest.approx(1.5)
    assert a.units[2] / a.units[1] == pytest.approx(1.5)
    assert sum(a.units) == pytest.approx(0.5)
    assert win.prompts.asked[-1][0] == "text"


def test_apportion_geometric_bad_increase_refused(win):
    win.select_rows([0])
    before = win.mdb.muscles[0].to_dict()
    win.prompts.add("-2")
    win.act_ap_geometric.trigger()
    assert win.mdb.muscles[0].to_dict() == before
    assert "> -1" in win.statusBar().currentMessage()


def test_apportion_equal_several_muscles_and_selected_fiber_type(win):
    from PySide6.QtCore import QItemSelection, QItemSelectionModel
    c = column(win, "ft:S")
    sel = QItemSelection(win.model.index(0, c), win.model.index(1, c))
    win.table.selectionModel().select(sel, QItemSelectionModel.ClearAndSelect)
    win.act_ap_equal.trigger()
    for r in (0, 1):
        s = win.mdb.muscles[r].alloc["S"]
        assert s.method == "equal" and s.units == pytest.approx([s.fraction / s.n_units] * s.n_units)
    assert win.mdb.muscles[0].alloc["F"].method == "default"   # not selected
    win.act_undo.trigger()
    assert win.mdb.muscles[0].alloc["S"].method == "default"


# -- manual distribution window -------------------------------------------------------
def test_distribution_edit_total_reapportions_by_method(qtbot, win):
    win.select_rows([1])          # Biceps long head: 0.1-geometric
    d = win.distribute()
    fts = d.fiber_types()
    edit_cell(qtbot, d.totals_view, fts.index("S"), 0, "0.3")
    a = win.mdb.muscles[1].alloc["S"]
    assert a.fraction == 0.3 and a.method == "geometric" and a.g == pytest.approx(0.1)
    assert sum(a.units) == pytest.approx(0.3)
    assert a.units[1] / a.units[0] == pytest.approx(1.1)
    assert d.units.data(d.units.index(0, fts.index("S"))) == f"{a.units[0]:.6g}"
    assert cell(win, 1, "ft:S") == "0.3/10"
    d.close()


def test_distribution_edit_unit_makes_manual_and_sets_total(qtbot, win):
    win.select_rows([0])
    d = win.distribute()
    fts = d.fiber_types()
    col = fts.index("S")
    edit_cell(qtbot, d.units_view, 1, col, "0.4")
    a = win.mdb.muscles[0].alloc["S"]
    assert a.method == "manual"
    assert a.units == pytest.approx([0.5 * 3 / 7, 0.4])
    assert a.fraction == pytest.approx(sum(a.units))
    assert d.totals.data(d.totals.index(col, 2)) == "manual"
    assert d.totals.data(d.totals.index(col, 0)) == f"{a.fraction:.6g}"
    order, thr = d.bars()
    assert len(order) == 5 and thr is not None and thr[-1] == pytest.approx(0.8 * sum(u for _f, u in order))
    # undo from the dialog
    qtbot.mouseClick(d.undo_button, Qt.LeftButton)
    assert win.mdb.muscles[0].alloc["S"].method == "default"
    assert d.units.data(d.units.index(1, col)) == f"{0.5 * 4 / 7:.6g}"
    # bad unit value refused, marked
    edit_cell(qtbot, d.units_view, 0, col, "abc")
    assert (0, "S") in d.units.invalid
    assert win.mdb.muscles[0].alloc["S"].method == "default"
    d.close()


def test_distribution_scrolls_for_many_units(qtbot, win):
    i = win.mdb.index("Song App E")
    d = win.distribute(i)
    assert d.units.rowCount() == 30
    d.resize(600, 400)
    d.units_view.scrollTo(d.units.index(29, 0))
    assert d.units_view.verticalScrollBar().maximum() > 0
    d.close()


# -- save checks -------------------------------------------------------------------
def _break_fractions(qtbot, win):
    edit_cell(qtbot, win.table, 0, column(win, "ft:S"), "0.7")   # S 0.7 + F 0.5 = 1.2


def test_save_untitled_asks_where(qtbot, tmp_path, win):
    p = tmp_path / "mine.json"
    win.prompts.add(str(p))
    win.act_save.trigger()
    assert p.exists() and win.mdb.path == str(p)
    assert win.windowTitle() == "mine.json[*] — Virtual Muscle Muscles" and not win.isWindowModified()
    d = json.loads(p.read_text())
    assert [m["name"] for m in d["muscles"]][0] == "Brachialis"


def test_save_fractions_rescale(qtbot, tmp_path, win):
    _break_fractions(qtbot, win)
    p = tmp_path / "m.mat"
    win.prompts.add(str(p), "Rescale")
    win.act_save_as.trigger()
    a = win.mdb.muscles[0].alloc
    assert a["S"].fraction + a["F"].fraction == pytest.approx(1)
    assert p.exists()
    assert vm_core.load(p)["Brachialis"].alloc["S"].fraction == pytest.approx(0.7 / 1.2)
    assert not win.isWindowModified()
    win.act_undo.trigger()        # the rescale is undoable
    assert win.mdb.muscles[0].alloc["S"].fraction == 0.7


def test_save_fractions_as_is(qtbot, tmp_path, win):
    _break_fractions(qtbot, win)
    p = tmp_path / "m.json"
    win.prompts.add(str(p), "Save as is")
    win.act_save_as.trigger()
    assert vm_core.load(p)["Brachialis"].alloc["S"].fraction == 0.7


def test_save_fractions_cancel(qtbot, tmp_path, win):
    _break_fractions(qtbot, win)
    p = tmp_path / "m.json"
    win.prompts.add(str(p), "Cancel")
    win.act_save_as.trigger()
    assert not p.exists() and win.isWindowModified()


def test_save_units_rescale(qtbot, tmp_path, win):
    win.mdb.muscles[0].alloc["S"].units = [0.1, 0.2]         # sum 0.3, fraction 0.5
    p = tmp_path / "m.json"
    win.prompts.add(str(p), "Rescale")
    win.act_save_as.trigger()
    assert sum(win.mdb.muscles[0].alloc["S"].units) == pytest.approx(0.5)
    assert win.prompts.asked[-1][0] == "choice" and "units of S" in win.prompts.asked[-1][2]
    assert p.exists()


def test_save_duplicate_names_refused(qtbot, tmp_path, win):
    edit_cell(qtbot, win.table, 1, column(win, "name"), "Brachialis")
    p = tmp_path / "m.json"
    win.prompts.add(str(p))
    win.act_save_as.trigger()
    assert not p.exists()
    assert any("unique" in t for k, _ti, t in win.prompts.messages if k == "error")


def test_save_zero_unit_warning_continue(qtbot, tmp_path, win):
    d = win.distribute(0)
    edit_cell(qtbot, d.units_view, 0, d.fiber_types().index("S"), "0")
    d.close()
    p = tmp_path / "m.json"
    win.prompts.add(str(p), "Save as is", "Continue")      # fractions now 0.786; then zero unit
    win.act_save_as.trigger()
    assert p.exists()
    assert "PCSA 0" in win.prompts.asked[-1][2]


def test_unnamed_rows_not_saved(qtbot, tmp_path, win):
    win.select_rows([6])
    win.act_add.trigger()
    assert win.model.rowCount() == 8 and win.mdb.muscles[7].name == ""
    p = tmp_path / "m.json"
    win.prompts.add(str(p))
    win.act_save_as.trigger()
    assert len(vm_core.load(p).muscles) == 7
    assert "not saved" in win.statusBar().currentMessage()


# -- fiber-type database change --------------------------------------------------------
def _renamed_human(tmp_path, old="S", new="Slow"):
    ftdb = vm_core.load(shipped.path(shipped.HUMAN))
    ftdb[old].name = new
    p = tmp_path / "renamed.json"
    ftdb.save(p)
    return p


def test_select_fiber_type_db_with_mapping(tmp_path, win):
    p = _renamed_human(tmp_path)
    units = list(win.mdb.muscles[0].alloc["S"].units)
    win.prompts.add(str(p), "Slow")
    win.act_select_ft.trigger()
    assert win.prompts.asked[-1][0] == "item" and "'S'" in win.prompts.asked[-1][2]
    a = win.mdb.muscles[0].alloc
    assert "S" not in a and a["Slow"].fraction == 0.5 and a["Slow"].units == pytest.approx(units)
    assert "renamed.json" in win.ft_label.text()
    assert win.model.headerData(column(win, "ft:Slow"), Qt.Horizontal).startswith("Slow")
    win.act_undo.trigger()
    assert "S" in win.mdb.muscles[0].alloc and "human_fiber_types.json" in win.ft_label.text()


def test_select_fiber_type_db_refused_when_too_few(tmp_path, win):
    ftdb = vm_core.load(shipped.path(shipped.HUMAN))
    ftdb.fiber_types = [ft for ft in ftdb.fiber_types if ft.name == "S"]
    p = tmp_path / "one.json"
    ftdb.save(p)
    win.prompts.add(str(p))
    win.act_select_ft.trigger()
    assert any("old database is kept" in t for k, _ti, t in win.prompts.messages if k == "error")
    assert win.mdb.fiber_type_db.path.endswith("human_fiber_types.json")


# -- clipboard ------------------------------------------------------------------------
def test_copy_paste_and_cut(win):
    win.select_rows([0])
    win.act_copy.trigger()
    assert "Brachialis" in win.clip_label.text()
    from PySide6.QtGui import QGuiApplication
    text = QGuiApplication.clipboard().text().splitlines()
    assert text[0].startswith("Muscle name\tMass (g)") and text[1].split("\t")[:2] == ["Brachialis", "140"]
    win.select_rows([6])
    win.act_paste.trigger()
    assert win.mdb.names()[7] == "Brachialis (2)"
    win.select_rows([1, 2])
    win.act_cut.trigger()
    assert win.mdb.names()[:2] == ["Brachialis", "Soleus"]
    assert "Biceps long head, Biceps short head" in win.clip_label.text()
    win.select_rows([0])
    win.act_paste.trigger()
    assert win.mdb.names()[1:3] == ["Biceps long head", "Biceps short head"]


def test_paste_between_databases_matches_fiber_types_by_name(qtbot, tmp_path, win):
    other = make_window(qtbot, vm_core.load(shipped.path(shipped.SAMPLE_MUSCLES)), compute=fake_compute)
    p = _renamed_human(tmp_path, "SS", "VerySlow")
    other.prompts.add(str(p), "VerySlow")
    other.act_select_ft.trigger()
    assert "SS" not in other.mdb.fiber_type_db
    win.select_rows([0])
    win.act_copy.trigger()
    other.set_clipboard(win.clipboard, "sample")
    other.select_rows([0])
    other.act_paste.trigger()
    assert other.mdb.names()[1] == "Brachialis (2)"
    assert other.mdb.muscles[1].alloc["S"].units == pytest.approx(win.mdb.muscles[0].alloc["S"].units)



def test_paste_into_differently_named_fiber_types_offers_the_mapping(qtbot, tmp_path, win):
    """Issue 11 item 11: a muscle using SS pasted into a database without SS
    asks what to use instead, as Open does (cancel pastes nothing)."""
    other = make_window(qtbot, vm_core.load(shipped.path(shipped.SAMPLE_MUSCLES)), compute=fake_compute)
    p = _renamed_human(tmp_path, "SS", "VerySlow")
    other.prompts.add(str(p), "VerySlow")
    other.act_select_ft.trigger()
    soleus = win.mdb["Soleus"]
    win.select_rows([win.mdb.index("Soleus")])
    win.act_copy.trigger()
    other.set_clipboard(win.clipboard, "sample")
    n = len(other.mdb.muscles)
    other.prompts.add(None)                       # cancel the mapping question
    other.act_paste.trigger()
    assert len(other.mdb.muscles) == n
    kind, _title, text = other.prompts.asked[-1]
    assert kind == "item" and "'SS'" in text
    other.prompts.add("VerySlow")
    other.select_rows([0])
    other.act_paste.trigger()
    assert len(other.mdb.muscles) == n + 1
    pasted = other.mdb.muscles[1]
    assert pasted.name == "Soleus (2)"
    assert pasted.allocation("VerySlow").fraction == pytest.approx(soleus.allocation("SS").fraction)
    assert pasted.allocation("VerySlow").n_units == soleus.allocation("SS").n_units
    other.act_undo.trigger()
    assert len(other.mdb.muscles) == n


def test_import_muscle_into_clipboard(reference_dir, win):
    win.prompts.add(str(reference_dir / "sample_muscles_original_layout.mat"), "Manual mix")
    win.act_import.trigger()
    assert [m.name for m in win.clipboard] == ["Manual mix"]
    assert "sample_muscles_original_layout.mat" in win.clip_label.text()
    win.select_rows([0])
    win.act_paste.trigger()
    assert win.mdb.names()[1] == "Manual mix"


# -- unsaved changes -------------------------------------------------------------------
def test_unsaved_changes_prompt_on_new_and_close(qtbot, tmp_path, win):
    edit_cell(qtbot, win.table, 0, column(win, "mass"), "111")
    win.prompts.add(None)                       # cancel
    win.act_new.trigger()
    assert win.mdb.muscles[0].mass == 111
    win.prompts.add("discard", "Shipped feline fiber types")
    win.act_new.trigger()
    assert win.mdb.muscles == [] and "feline" in win.ft_label.text()
    win.act_add.trigger()
    win.prompts.add(None)
    assert not win.close()                      # window close cancelled
    assert win.isVisible()
    p = tmp_path / "saved.json"
    win.prompts.add("save", str(p))
    win.act_close.trigger()                     # save, then the sample opens again
    assert p.exists() and len(win.mdb.muscles) == 7


def test_open_recent(reference_dir, win):
    f = str(reference_dir / "sample_muscles_original_layout.mat")
    win.recent.add(f)
    win.fill_recent()
    acts = [a for a in win.recent_menu.actions() if a.text() == f]
    acts[0].trigger()
    assert win.mdb.path == f


def test_open_with_renamed_fiber_type_asks_mapping(tmp_path, win):
    import shutil
    ftdb = vm_core.load(shipped.path(shipped.HUMAN))
    ftdb["F"].name = "Fast"
    ftdb.save(tmp_path / "human_fiber_types.json")
    shutil.copy(shipped.path(shipped.SAMPLE_MUSCLES), tmp_path / "m.json")
    win.prompts.add(str(tmp_path / "m.json"), "Fast")
    win.act_open.trigger()
    assert win.prompts.asked[-1][0] == "item" and "'F'" in win.prompts.asked[-1][2]
    assert win.mdb.muscles[0].alloc["Fast"].fraction == 0.5
    assert any("now uses" in t for _k, _ti, t in win.prompts.messages)
    assert not win.isWindowModified()


def test_move_muscle_and_comments(win):
    win.table.setCurrentIndex(win.model.index(0, 1))
    win.act_move_down.trigger()
    assert win.mdb.names()[:2] == ["Biceps long head", "Brachialis"]
    assert win.table.currentIndex().row() == 1
    win.act_move_up.trigger()
    assert win.mdb.names()[0] == "Brachialis"
    win.prompts.add("my notes")
    win.act_comments.trigger()
    assert win.mdb.comments == "my notes"
    win.act_undo.trigger()
    assert win.mdb.comments.startswith("Sample muscles")


@pytest.mark.parametrize("answer", ["Save as is", "Cancel"])
def test_save_units_as_is_or_cancel(tmp_path, win, answer):
    win.mdb.muscles[0].alloc["S"].units = [0.1, 0.2]
    p = tmp_path / "m.json"
    win.prompts.add(str(p), answer)
    win.act_save_as.trigger()
    assert p.exists() == (answer == "Save as is")
    assert win.mdb.muscles[0].alloc["S"].units == [0.1, 0.2]


def test_save_zero_unit_warning_cancel(qtbot, tmp_path, win):
    d = win.distribute(0)
    edit_cell(qtbot, d.units_view, 0, d.fiber_types().index("S"), "0")
    d.close()
    p = tmp_path / "m.json"
    win.prompts.add(str(p), "Rescale", "Cancel")
    win.act_save_as.trigger()
    assert not p.exists()
    assert "PCSA 0" in win.prompts.asked[-1][2]


def test_distribution_edit_unit_count(qtbot, win):
    d = win.distribute(0)
    col = d.fiber_types().index("F")
    edit_cell(qtbot, d.totals_view, col, 1, "4")
    a = win.mdb.muscles[0].alloc["F"]
    assert a.n_units == 4 and len(a.units) == 4 and sum(a.units) == pytest.approx(0.5)
    assert d.units.rowCount() == 4
    edit_cell(qtbot, d.totals_view, col, 1, "2.5")
    assert win.mdb.muscles[0].alloc["F"].n_units == 4
    assert (col, "n_units") in d.totals.invalid
    d.close()


def test_open_recent_missing_file_is_forgotten(tmp_path, win):
    gone = str(tmp_path / "gone.json")
    win.recent.add(gone)
    win.fill_recent()
    [a for a in win.recent_menu.actions() if a.text() == gone][0].trigger()
    assert gone not in win.recent.paths()
    assert win.prompts.messages[-1][0] == "warning"


def test_open_asks_about_unsaved_changes(qtbot, reference_dir, win):
    edit_cell(qtbot, win.table, 0, column(win, "Ur"), "0.6")
    win.prompts.add(None)
    win.act_open.trigger()
    assert win.mdb.muscles[0].Ur == 0.6 and win.prompts.asked[-1][0] == "unsaved_changes"
    win.prompts.add("discard", str(reference_dir / "sample_muscles_original_layout.mat"))
    win.act_open.trigger()
    assert win.model.rowCount() == 5 and not win.isWindowModified()
