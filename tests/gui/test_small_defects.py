"""Issue 11 item 17: the smaller defects, each driven through the real widgets."""
from __future__ import annotations

import pytest
from PySide6.QtCore import Qt
from PySide6.QtWidgets import QApplication, QPlainTextEdit

import vm_core
from vm_core import shipped
from vm_core.errors import MappingError
from vm_core.fibertypes import FiberTypeDatabase
from vm_core.muscles import MuscleDatabase
from vm_core.naming import unique_name

from .fibertypes_fixtures import cell as ft_cell
from .fibertypes_fixtures import edit_cell as ft_edit
from .fibertypes_fixtures import make_window as make_ft_window  # noqa: F401  (fixture)
from .fibertypes_fixtures import trigger, type_into
from .muscles_helpers import column, edit_cell, make_window


def _fake_compute(job):
    return {"curves": [], "extra": [], "notes": []}


@pytest.fixture
def win(qtbot):
    return make_window(qtbot, compute=_fake_compute)


def test_one_fiber_type_free_is_singular():
    ft = shipped.open_untitled(shipped.HUMAN)
    mdb = MuscleDatabase(ft, [])
    mdb.add_muscle()
    mdb.set_fraction_units(0, "SS", 0.5, 1)
    mdb.set_fraction_units(0, "S", 0.5, 1)
    one = FiberTypeDatabase()
    one.add_copy(None, "X")
    with pytest.raises(MappingError, match="has 1 fiber type free"):
        mdb.mapping_needed(one)


def test_empty_tendon_entry_undo_text_names_the_stored_value(qtbot, win):
    edit_cell(qtbot, win.table, 0, column(win, "L0T"), "")
    assert win.undo_stack.undoText() == "Set Tendon L0T of Brachialis to 0.1 cm"


def test_v05_undo_text_shows_the_stored_negative_value(qtbot, make_ft_window):
    w = make_ft_window(answers=[False])           # do not scale f0.5
    ft_edit(qtbot, w, "v05", 0, "1")
    assert w.db.fiber_types[0].v05 == -1
    assert w.undo_stack.undoText().startswith(f"Set V0.5 of {w.db.fiber_types[0].name} to -1 L0/s")


def test_a_name_of_spaces_is_no_name(qtbot, win):
    edit_cell(qtbot, win.table, 0, column(win, "name"), "   ")
    assert win.mdb.muscles[0].name == ""


def test_duplicate_names_marked_while_typing(qtbot, win, make_ft_window):
    edit_cell(qtbot, win.table, 1, column(win, "name"), "Brachialis")
    ix = win.model.index(1, column(win, "name"))
    assert win.model.data(ix, Qt.BackgroundRole) is not None
    assert "Another muscle" in win.model.data(ix, Qt.ToolTipRole)
    w = make_ft_window()
    ft_edit(qtbot, w, "name", 1, w.db.fiber_types[0].name)
    assert w.model.data(ft_cell(w, "name", 0), Qt.BackgroundRole) is not None
    assert "Another fiber type" in w.model.data(ft_cell(w, "name", 1), Qt.ToolTipRole)


def test_undo_clears_a_refused_mark(qtbot, win):
    edit_cell(qtbot, win.table, 0, column(win, "mass"), "150")
    edit_cell(qtbot, win.table, 2, column(win, "L0"), "abc")
    ix = win.model.index(2, column(win, "L0"))
    assert win.model.data(ix, Qt.ToolTipRole).startswith("Refused")
    win.act_undo.trigger()
    assert not (win.model.data(ix, Qt.ToolTipRole) or "").startswith("Refused")


def test_no_op_edits_push_nothing(qtbot, win):
    edit_cell(qtbot, win.table, 0, column(win, "L0"), f"{win.mdb.muscles[0].L0:.1f}")   # 9.0 over 9
    s = win.mdb.muscles[0].allocation("S")
    edit_cell(qtbot, win.table, 0, column(win, "ft:S"), f"{s.fraction:.2f}/{s.n_units}")
    assert win.undo_stack.count() == 0


def test_reload_unchanged_fiber_types_pushes_nothing(qtbot, win, tmp_path):
    p = tmp_path / "ft.json"
    vm_core.load(shipped.path(shipped.HUMAN)).save(p)
    win.select_fiber_type_db(str(p))
    n = win.undo_stack.count()
    win.act_reload_ft.trigger()
    assert win.undo_stack.count() == n and "unchanged" in win.statusBar().currentMessage()


def test_f05_question_names_the_new_value(qtbot, make_ft_window):
    w = make_ft_window(answers=[False])
    ft_edit(qtbot, w, "f05", 0, "12.5")
    kind, _title, text = w.prompts.asked[-1]
    assert "to 12.5 pps" in text


def test_cut_shows_as_cut_in_the_undo_list(qtbot, win, make_ft_window):
    win.select_rows([0])
    win.act_cut.trigger()
    assert win.undo_stack.undoText().startswith("Cut muscle Brachialis")
    w = make_ft_window()
    w.prompts.add("1: " + w.db.fiber_types[0].name)
    trigger(w, "action_cut")
    assert w.undo_stack.undoText().startswith("Cut fiber type")


def test_a_copy_of_a_copy_is_numbered_on(qtbot, win):
    assert unique_name("S (2)", ["S", "S (2)"]) == "S (3)"
    win.select_rows([0])
    win.act_copy.trigger()
    win.act_paste.trigger()                  # Brachialis (2)
    win.select_rows([1])
    win.act_copy.trigger()
    win.act_paste.trigger()
    assert "Brachialis (3)" in win.mdb.names() and "Brachialis (2) (2)" not in win.mdb.names()


def test_comments_edited_in_a_multiline_editor(qtbot, win, make_ft_window):
    win.prompts.add("line one\nline two")
    win.act_comments.trigger()
    assert win.prompts.asked[-1][0] == "multiline_text" and win.mdb.comments == "line one\nline two"
    w = make_ft_window()
    w.edit_general_parameters()
    gw = w.general_window
    ix = gw.model.index(gw.model.row_of("comments"), gw.model.VALUE)
    gw.table.setCurrentIndex(ix)
    gw.table.edit(ix)
    assert isinstance(gw.table.indexWidget(ix), QPlainTextEdit)


def test_lr1_unit_and_help_agree():
    from vm_core.fibertypes import GENERAL_UNITS
    from vm_gui.fibertypes.helptexts import GENERAL_HELP
    assert GENERAL_UNITS["Lr1"] == "Lmax" and "Lmax" in GENERAL_HELP["Lr1"]


def test_general_parameter_undo_text_names_the_field_as_the_window_does(qtbot, make_ft_window):
    w = make_ft_window()
    w.edit_general_parameters()
    gw = w.general_window
    type_into(qtbot, gw.table, gw.model.index(gw.model.row_of("cT"), gw.model.VALUE), "30")
    shown = gw.model.data(gw.model.index(gw.model.row_of("cT"), 0))
    assert w.undo_stack.undoText().lower().startswith("set " + shown.lower().split(" (")[0].lower())


def test_unwritable_destination_named_not_a_temporary_file(qtbot, win, tmp_path):
    dest = tmp_path / "no such folder" / "m.json"
    win.prompts.add(str(dest))
    win.act_save_as.trigger()
    (kind, _t, text), = [m for m in win.prompts.messages if m[0] == "error"]
    assert str(dest) in text and ".tmp" not in text


def test_f1_in_the_distribution_window_shows_apportioning(qtbot, win):
    d = win.distribute(0)
    d.show()
    d.activateWindow()
    qtbot.waitUntil(d.isActiveWindow, timeout=5000)
    qtbot.keyClick(d.units_view, Qt.Key_F1)
    QApplication.processEvents()
    assert list(win.help_windows) == ["apportioning"]


# -- 6-8: the core's rules shown by the app -----------------------------------------------
@pytest.mark.parametrize("text", ["0.5/1e9", "0.5/1001"])
def test_unit_count_above_the_limit_refused_with_its_message(qtbot, win, text):
    edit_cell(qtbot, win.table, 0, column(win, "ft:S"), text)
    ix = win.model.index(0, column(win, "ft:S"))
    tip = win.model.data(ix, Qt.ToolTipRole)
    assert tip.startswith("Refused") and "1000" in tip
    assert win.undo_stack.count() == 0 and win.mdb.muscles[0].allocation("S").n_units == 2


def test_implausible_lmax_marked_asked_at_save_and_refused_at_export(qtbot, win, tmp_path):
    i = win.mdb.index("Soleus")
    edit_cell(qtbot, win.table, i, column(win, "Lpath"), "3")
    ix = win.model.index(i, column(win, "lmax"))
    assert float(win.model.data(ix)) < 0
    assert win.model.data(ix, Qt.BackgroundRole) is not None and "plausible" in win.model.data(ix, Qt.ToolTipRole)
    out = tmp_path / "m.json"
    win.prompts.add(str(out), "Cancel")
    win.act_save_as.trigger()
    kind, title, text = win.prompts.asked[-1]
    assert kind == "choice" and "Soleus" in text and not out.exists()
    win.prompts.add(str(out), "Save as is")
    win.act_save_as.trigger()
    assert out.exists() and not win.is_modified()
    win.select_rows([i])
    win.prompts.add("Export as is", str(tmp_path / "soleus.model.json"))
    win.act_export.trigger()
    (_k, etitle, etext), = [m for m in win.prompts.messages if m[0] == "error"]
    assert "Soleus" in etext and "Lmax" in etext
    assert not (tmp_path / "soleus.model.json").exists()


def test_mat_save_as_writes_a_mat_fiber_type_copy_and_says_so(qtbot, win, tmp_path):
    out = tmp_path / "sample.mat"
    win.prompts.add(str(out))
    win.act_save_as.trigger()
    copy = tmp_path / "human_fiber_types.mat"
    assert out.exists() and copy.exists()
    assert str(copy) in win.statusBar().currentMessage()
    back = vm_core.load(out)
    assert back.fiber_type_db.names() == win.mdb.fiber_type_db.names()
    assert back.names() == [m.name for m in win.mdb.muscles if m.name]


def test_all_zero_fiber_type_draws_without_a_warning(qtbot, make_ft_window):
    """Under the strict configuration a NumPy 'All-NaN slice' warning while
    drawing the curves of an all-zero fiber type fails this test."""
    from vm_core.fibertypes import NUMERIC_FIELDS, FiberType
    db = FiberTypeDatabase()
    ft = FiberType(name="Z")
    for a in NUMERIC_FIELDS:
        setattr(ft, a, 0.0)
    db.fiber_types.append(ft)
    w = make_ft_window(db)
    w.resize(1200, 800)
    w.grab()
    QApplication.processEvents()
    assert w.curves is not None and w.db.fiber_types[0].name == "Z"
    # then V0.5 and f0.5 typed into it (as for a type read with zero coefficients): their marks
    # would sit on curves that have no value; a scatter of NaN alone made pyqtgraph warn
    ft_edit(qtbot, w, "v05", 0, "1")
    ft_edit(qtbot, w, "f05", 0, "10")
    assert (ft.v05, ft.f05) == (-1, 10)
    w.grab()
    QApplication.processEvents()
    assert not [n for n, *_ in w.curves.curves() if n.startswith(("fv: V0.5", "af: f0.5"))]
