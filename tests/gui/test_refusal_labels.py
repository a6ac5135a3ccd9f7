"""Issue 11, item 17: refusals name fields as the window shows them (its row,
column or form label), never by the core's attribute names; and (item 1 / 15)
the actions that open the parameters window commit the cell being typed."""
from __future__ import annotations

import pytest
from PySide6.QtCore import Qt
from PySide6.QtGui import QAction
from PySide6.QtWidgets import QApplication, QLabel, QLineEdit

from vm_core.fibertypes import FIELD_LABELS, GENERAL_FIELDS

from .fibertypes_fixtures import make_window as make_ft_window  # noqa: F401  (fixture)
from .fibertypes_fixtures import type_into
from .muscles_helpers import column, edit_cell, make_window


def _fake_compute(job):
    return {"curves": [], "extra": [], "notes": []}


def _status(w) -> str:
    return w.statusBar().currentMessage()


# ------------------------------------------------------------------ vm-fibertypes
def test_every_main_grid_row_is_named_by_its_header(qtbot, make_ft_window):
    w = make_ft_window()
    m = w.model
    for row, attr in enumerate(m.FIELDS):
        if attr in ("name", "comments"):
            continue
        header = m.headerData(row, Qt.Vertical)                 # 'f0.5 (pps)', 'Recruitment rank'
        label = FIELD_LABELS[attr]
        assert header.startswith(label)
        type_into(qtbot, w.table, m.index(row, 0), "abc")
        tip = m.data(m.index(row, 0), Qt.ToolTipRole)
        assert f"{label} = 'abc'" in _status(w) and f"{label} = 'abc'" in tip, (attr, _status(w))


def test_every_coefficient_is_named_by_its_row(qtbot, make_ft_window):
    w = make_ft_window()
    w.edit_coefficients(0)
    cw = w.coefficients_window
    m = cw.model
    for row in range(m.rowCount()):
        shown = m.data(m.index(row, 1))                         # the 'Coefficient' column
        type_into(qtbot, cw.table, m.index(row, m.VALUE), "x1")
        assert f"{shown} = 'x1' refused" in _status(w), (shown, _status(w))


def test_general_parameters_are_named_by_their_rows_not_attributes(qtbot, make_ft_window):
    w = make_ft_window()
    w.edit_general_parameters()
    gw = w.general_window
    m = gw.model
    attrs = [a for a, *_ in GENERAL_FIELDS if a != "sarcomere_length"]
    assert attrs == m.attrs[:-1]
    for attr in attrs:
        row = m.row_of(attr)
        shown = m.data(m.index(row, 0))                         # 'Specific tension', 'PE1 rest length (Lr1)'
        type_into(qtbot, gw.table, m.index(row, m.VALUE), "abc")
        message = _status(w)
        assert f"{shown} = 'abc' refused" in message, (attr, message)
        assert f"{attr} =" not in message
        assert f"{shown} = 'abc'" in m.data(m.index(row, m.VALUE), Qt.ToolTipRole)
    # a rule's refusal too: specific tension must be > 0
    type_into(qtbot, gw.table, m.index(m.row_of("specific_tension"), m.VALUE), "-2")
    assert "Specific tension = '-2' refused: must be > 0" in _status(w)
    # and the undo list names an accepted edit by the same label
    row = m.row_of("Lr1")
    type_into(qtbot, gw.table, m.index(row, m.VALUE), "1.2")
    assert w.undo_stack.text(w.undo_stack.count() - 1) == f"Set {m.data(m.index(row, 0))} to 1.2 Lmax"


def test_sarcomere_length_is_named_by_its_field_label(qtbot, make_ft_window):
    w = make_ft_window(answers=[True])
    label = [lab.text() for lab in w.findChildren(QLabel) if lab.buddy() is None
             and "sarcomere" in lab.text().lower() and lab.text().endswith(":")]
    assert label == ["Optimal sarcomere length (um):"]
    e = w.sarcomere_edit
    e.setFocus()
    e.selectAll()
    qtbot.keyClicks(e, "two")
    qtbot.keyClick(e, Qt.Key_Return)
    assert "Optimal sarcomere length = 'two' refused" in _status(w)
    assert "sarcomere_length" not in _status(w) and "sarcomere_length" not in e.toolTip()
    e.selectAll()
    qtbot.keyClicks(e, "-1")
    qtbot.keyClick(e, Qt.Key_Return)
    assert w.db.general.sarcomere_length == 2.4
    assert "Optimal sarcomere length = '-1' refused: must be > 0" in _status(w), _status(w)


# ------------------------------------------------------------------ vm-muscles
@pytest.fixture
def win(qtbot):
    return make_window(qtbot, compute=_fake_compute)


@pytest.mark.parametrize("key, text", [("mass", "abc"), ("L0", "-1"), ("L0T", "0"), ("Lpath", "x"),
                                       ("Ur", "2")])
def test_muscle_columns_are_named_by_their_headers(qtbot, win, key, text):
    c = column(win, key)
    shown = win.model.headerData(c, Qt.Horizontal).split("\n")[0]    # 'Tendon L0T'
    edit_cell(qtbot, win.table, 0, c, text)
    message = _status(win)
    assert f"{shown} = '{text}' refused" in message
    tip = win.model.data(win.model.index(0, c), Qt.ToolTipRole)
    assert f"{shown} = '{text}' refused" in tip


@pytest.mark.parametrize("text, part", [("abc", ""), ("2", "P in "), ("0.5/1e9", "N in "), ("0.5/x", "N in ")])
def test_fiber_type_columns_are_named_by_their_headers(qtbot, win, text, part):
    ft = win.mdb.columns()[1]
    c = win.model.fiber_type_column(ft)
    header = win.model.headerData(c, Qt.Horizontal).replace("\n", " ")   # 'S (PCSA/units)'
    edit_cell(qtbot, win.table, 0, c, text)
    message = _status(win)
    assert f"{part}{header} = " in message, message
    assert f"units of {ft}" not in message and f"fraction of {ft}" not in message


def _distribution(qtbot, win):
    win.select_rows([0])
    d = win.distribute(0)
    qtbot.waitExposed(d)
    return d


def test_distribution_cells_are_named_by_their_headers(qtbot, win):
    d = _distribution(qtbot, win)
    k = [j for j, f in enumerate(d.fiber_types()) if d.muscle.allocation(f).n_units][0]
    ft = d.fiber_types()[k]
    t = d.totals
    p_header, n_header = t.headerData(0, Qt.Horizontal), t.headerData(1, Qt.Horizontal)
    assert t.headerData(k, Qt.Vertical) == ft
    type_into(qtbot, d.totals_view, t.index(k, 0), "1.5")
    assert f"{p_header} of {ft} = '1.5' refused" in d.note.text(), d.note.text()
    type_into(qtbot, d.totals_view, t.index(k, 1), "1e9")
    assert f"{n_header} of {ft} = '1e9' refused" in d.note.text()
    assert f"{n_header} of {ft}" in t.data(t.index(k, 1), Qt.ToolTipRole)
    u = d.units
    unit_row = u.headerData(0, Qt.Vertical)                  # 'Unit 1'
    assert u.headerData(k, Qt.Horizontal) == ft
    type_into(qtbot, d.units_view, u.index(0, k), "7")
    assert f"{unit_row} of {ft} = '7' refused" in d.note.text(), d.note.text()
    assert f"{unit_row} of {ft}" in _status(win)
    d.close()


def test_export_refusal_names_the_muscle_column(qtbot, win, tmp_path):
    """A mass the entry accepts but no model takes (SPEC 1.5's plausible
    range): the export's refusal names the column, not the attribute."""
    i = win.mdb.index("Brachialis")
    edit_cell(qtbot, win.table, i, column(win, "mass"), "5000")
    assert win.mdb.muscles[i].mass == 5000
    win.select_rows([i])
    win.prompts.add(str(tmp_path / "b.model.json"))
    win.act_export.trigger()
    (_k, _title, text), = [m for m in win.prompts.messages if m[0] == "error"]
    assert "Mass = 5000.0 refused: outside the plausible range" in text and "mass =" not in text


def test_preview_refusal_names_the_muscle_column(qtbot):
    from vm_gui.muscles import preview_compute
    w = make_window(qtbot, compute=preview_compute.compute)
    i = w.mdb.index("Brachialis")
    edit_cell(qtbot, w.table, i, column(w, "mass"), "5000")
    w.select_rows([i])
    assert w.wait_for_idle()
    err = w.preview.last_result.get("error", "")
    assert "Mass = 5000.0 refused" in err and "mass =" not in err, err


# --------------------------------------------- the parameters window's actions commit first
def _open_editor(qtbot, view, index, text) -> QLineEdit:
    view.setFocus()
    view.setCurrentIndex(index)
    view.edit(index)
    editor = view.indexWidget(index)
    editor.selectAll()
    qtbot.keyClicks(editor, text)          # typed, not committed
    return editor


@pytest.mark.parametrize("action", ["action_general_specific_tension", "action_general_cT"])
def test_parameter_actions_commit_the_cell_being_typed(qtbot, win, action):
    from vm_gui.muscles.params import FiberTypeParamsDialog
    i = win.mdb.index("Brachialis")
    _open_editor(qtbot, win.table, win.model.index(i, column(win, "mass")), "77")
    assert win.mdb.muscles[i].mass != 77
    win.findChild(QAction, action).trigger()
    # committed before the window opened: one undoable step, the value on the database
    assert win.mdb.muscles[i].mass == 77
    assert win.undo_stack.count() == 1 and "Mass" in win.undo_stack.text(0)
    shown = [d for d in win.secondary_windows if isinstance(d, FiberTypeParamsDialog) and d.isVisible()]
    assert len(shown) == 1
    shown[0].close()


def test_strategy_and_output_actions_commit_the_cell_being_typed(qtbot, win):
    i = win.mdb.index("Brachialis")
    _open_editor(qtbot, win.table, win.model.index(i, column(win, "L0")), "9.5")
    win.findChild(QAction, "strategy:natural-continuous").trigger()
    _open_editor(qtbot, win.table, win.model.index(i, column(win, "Lpath")), "30")
    win.findChild(QAction, "output:activation").trigger()
    QApplication.processEvents()
    texts = [win.undo_stack.text(k) for k in range(win.undo_stack.count())]
    assert len(texts) == 4 and "L0" in texts[0] and "strategy" in texts[1] and "Lpath" in texts[2] \
        and "outputs" in texts[3], texts
    assert (win.mdb.muscles[i].L0, win.mdb.muscles[i].Lpath) == (9.5, 30)


def test_next_fiber_commits_the_coefficient_to_the_type_it_was_typed_for(qtbot, make_ft_window):
    w = make_ft_window()
    w.edit_coefficients(0)
    cw = w.coefficients_window
    m = cw.model
    first, second = w.db.fiber_types[0], w.db.fiber_types[1]
    old = second.cY
    _open_editor(qtbot, cw.table, m.index(m.row_of("cY"), m.VALUE), "0.123")
    qtbot.mouseClick(cw.next_button, Qt.LeftButton)
    QApplication.processEvents()
    assert first.cY == 0.123 and second.cY == old
    assert m.fiber() is second


def test_headers_that_refusals_quote_are_shown_whole(qtbot, win):
    """Each column is at least as wide as its header ('S (PCSA/units)', the
    name refusals use), the names column wide enough for a muscle's name."""
    h = win.table.horizontalHeader()
    assert h.sectionSize(0) >= 170
    for c in range(1, win.model.columnCount()):
        assert h.sectionSize(c) >= h.sectionSizeHint(c), win.model.headerData(c, Qt.Horizontal)
    win.act_add.trigger()                      # a reset of the table keeps them
    for c in range(1, win.model.columnCount()):
        assert h.sectionSize(c) >= h.sectionSizeHint(c)


def test_distribution_counts_units_in_whole_numbers(qtbot, win):
    d = _distribution(qtbot, win)
    n = sum(d.muscle.allocation(f).n_units for f in d.fiber_types())
    ticks = d.plot.getPlotItem().getAxis("bottom").tickValues(0.3, n + 0.7, 600)
    values = [v for _spacing, vs in ticks for v in vs]
    assert values and all(float(v).is_integer() for v in values), values
    d.close()
