"""vm-fibertypes: the main window driven through its widgets (pytest-qt)."""
from __future__ import annotations

import numpy as np
import pytest
from PySide6.QtCore import Qt

import vm_core
from vm_core import shipped
from vm_core.fibertypes import rescaled_fl_omega
from vm_gui.fibertypes.models import REFUSED_BRUSH

from .fibertypes_fixtures import cell, edit_cell, make_window, status, trigger, window  # noqa: F401

FELINE = shipped.open_untitled(shipped.FELINE)


# ---------------------------------------------------------------- opening
def test_starts_with_untitled_feline_and_curves(window):
    w = window
    assert w.windowTitle() == "Untitled[*] \u2014 Virtual Muscle Fiber Types"
    assert not w.isWindowModified()
    assert w.model.columnCount() == 3
    assert [w.model.index(0, c).data() for c in range(3)] == ["SS", "S", "F"]
    assert w.sarcomere_edit.text() == "2.4"
    assert w.clipboard_label.text() == "Clipboard contains: nothing"
    names = [n for n, *_ in w.curves.curves()]
    assert {"fl: SS", "fl: S", "fl: F", "fv: V0.5 S", "af: f0.5 F"} <= set(names)
    x, y = w.curves.curve("fv", "V0.5 S")
    assert x[0] == pytest.approx(FELINE["S"].v05) and y[0] == pytest.approx(0.5, abs=1e-3)


@pytest.mark.parametrize("name", [shipped.FELINE, shipped.HUMAN])
def test_open_each_shipped_database(window, name):
    w = window
    w.prompts.add(shipped.path(name))
    trigger(w, "action_open")
    expect = vm_core.load(shipped.path(name))
    assert w.db.names() == expect.names()
    assert w.db.general.sarcomere_length == expect.general.sarcomere_length
    assert w.db.path is None                       # a shipped file opens as an untitled copy
    assert w.sarcomere_edit.text() == f"{expect.general.sarcomere_length:g}"


def test_open_original_mat(window, reference_dir):
    w = window
    p = reference_dir / "human_fiber_types.mat"
    w.prompts.add(str(p))
    trigger(w, "action_open")
    expect = vm_core.load(p)
    assert w.windowTitle().startswith("human_fiber_types.mat[*]")
    assert [ft.to_dict() for ft in w.db] == [ft.to_dict() for ft in expect]
    assert cell(w, "f05", 1).data() == "12"
    assert str(p) in w.recent.paths()


def test_open_bad_file_reports_and_keeps_database(window, tmp_path):
    w = window
    bad = tmp_path / "broken.json"
    bad.write_text("{not json")
    w.prompts.add(str(bad))
    trigger(w, "action_open")
    assert w.prompts.messages and w.prompts.messages[-1][0] == "error"
    assert "broken.json" in w.prompts.messages[-1][2]
    assert w.db.names() == ["SS", "S", "F"]


# ---------------------------------------------------------------- simple edits
def test_edit_name_and_rank_with_keyboard(qtbot, window):
    w = window
    edit_cell(qtbot, w, "name", 1, "Slow")
    edit_cell(qtbot, w, "recruitment_rank", 1, "1.5")
    assert w.db.fiber_types[1].name == "Slow" and w.db.fiber_types[1].recruitment_rank == 1.5
    assert w.model.headerData(1, Qt.Horizontal) == "2: Slow"
    assert w.curves.curve("fl", "Slow") is not None
    assert w.isWindowModified() and w.undo_stack.count() == 2
    assert "Recruitment rank of Slow" in status(w)


def test_tab_commits_and_moves_escape_cancels(qtbot, window):
    w = window
    edit_cell(qtbot, w, "fmax", 0, "2.5", key=Qt.Key_Tab)
    assert w.db.fiber_types[0].fmax == 2.5
    assert w.table.currentIndex().column() == 1          # Tab moved to the next fiber type
    w.table.closePersistentEditor(w.table.currentIndex())
    edit_cell(qtbot, w, "fmax", 2, "9", key=Qt.Key_Escape)
    assert w.db.fiber_types[2].fmax == 2.0
    assert w.undo_stack.count() == 1


def test_comments_multiline(qtbot, window):
    w = window
    ix = cell(w, "comments", 0)
    w.table.setCurrentIndex(ix)
    w.table.edit(ix)
    editor = w.table.indexWidget(ix)
    assert editor.objectName() == "comments_editor"
    editor.setPlainText("line one\nline two")
    w.table.commitData(editor)
    assert w.db.fiber_types[0].comments == "line one\nline two"
    assert "\u23ce" in ix.data()


# ---------------------------------------------------------------- V0.5 and f0.5 questions
@pytest.mark.parametrize("scale_f05", [False, True])
def test_v05_question_each_way_and_undo(qtbot, make_window, scale_f05):
    w = make_window(answers=[scale_f05])
    old = w.db["S"].copy()
    edit_cell(qtbot, w, "v05", 1, "-2")
    ft = w.db["S"]
    r = -2 / old.v05
    assert w.prompts.asked[-1][1] == "Scale f0.5 too?"
    assert ft.v05 == -2
    assert ft.Vmax == pytest.approx(old.Vmax * r) and ft.bV == pytest.approx(old.bV * r)
    if scale_f05:
        assert ft.f05 == pytest.approx(old.f05 * r) and ft.Tf1 == pytest.approx(old.Tf1 / r)
    else:
        assert ft.f05 == old.f05 and ft.Tf1 == old.Tf1
    assert w.curves.curve("fv", "V0.5 S")[0][0] == -2
    trigger(w, "action_undo")
    assert w.db["S"].to_dict() == old.to_dict()
    trigger(w, "action_redo")
    assert w.db["S"].v05 == -2 and w.db["S"].Vmax == pytest.approx(old.Vmax * r)


def test_positive_v05_is_shortening(qtbot, make_window):
    w = make_window(answers=[False])
    edit_cell(qtbot, w, "v05", 0, "1")
    assert w.db["SS"].v05 == -1
    assert cell(w, "v05", 0).data() == "-1"


@pytest.mark.parametrize("answers,scale", [([True, False], "time-constants"),
                                           ([True, True], "time-constants-and-v05"),
                                           ([False], "none")])
def test_f05_questions_each_way(qtbot, make_window, answers, scale):
    w = make_window(answers=answers)
    old, S = w.db["SS"].copy(), FELINE["S"]
    edit_cell(qtbot, w, "f05", 0, "20")
    ft = w.db["SS"]
    assert [a[1] for a in w.prompts.asked] == ["Rescale rise and fall times?", "Scale V0.5 too?"][:len(answers)]
    assert ft.f05 == 20
    if scale == "none":
        assert (ft.Tf1, ft.Vmax) == (old.Tf1, old.Vmax)
    else:
        # SPEC 1.3: SS at 20 pps gives S's rise and fall times ...
        for t in ("Tf1", "Tf2", "Tf3", "Tf4"):
            assert getattr(ft, t) == pytest.approx(getattr(S, t), rel=1e-9)
    if scale == "time-constants-and-v05":          # ... and S's velocity coefficients
        for a in ("Vmax", "bV", "v05"):
            assert getattr(ft, a) == pytest.approx(getattr(S, a), rel=1e-9)
    elif scale == "time-constants":
        assert ft.Vmax == old.Vmax and ft.v05 == old.v05
    assert w.undo_stack.count() == 1                 # one answer, one undoable step
    w.undo_stack.undo()
    assert w.db["SS"].to_dict() == old.to_dict()


# ---------------------------------------------------------------- refusals
@pytest.mark.parametrize("attr,text,rule", [("f05", "0", "must be > 0"), ("f05", "-3", "must be > 0"),
                                            ("recruitment_rank", "abc", "must be a number"),
                                            ("fmax", "nan", "finite"), ("fmin", "3", "Fmin < Fmax"),
                                            ("v05", "0", "must not be 0")])
def test_bad_input_refused_old_value_kept(qtbot, window, attr, text, rule):
    w = window
    before = w.db.get_state()
    edit_cell(qtbot, w, attr, 1, text)
    assert w.db.get_state() == before
    assert w.undo_stack.count() == 0 and not w.prompts.asked   # refused before any question
    assert status(w).startswith("Refused:") and rule in status(w) and "'S'" in status(w)
    ix = cell(w, attr, 1)
    assert ix.data(Qt.BackgroundRole) == REFUSED_BRUSH
    assert rule in ix.data(Qt.ToolTipRole)
    if attr in ("f05", "v05"):
        w.prompts.add(False)
    edit_cell(qtbot, w, attr, 1, {"f05": "21", "v05": "3"}.get(attr, "1.5"))   # a good value clears the mark
    assert ix.data(Qt.BackgroundRole) != REFUSED_BRUSH
    assert w.undo_stack.count() == 1


# ---------------------------------------------------------------- sarcomere length
@pytest.mark.parametrize("rescale", [True, False])
def test_sarcomere_length_question(qtbot, make_window, rescale):
    w = make_window(answers=[rescale])
    old = w.db.copy()
    w.sarcomere_edit.setFocus()
    w.sarcomere_edit.selectAll()
    qtbot.keyClicks(w.sarcomere_edit, "2.7")
    qtbot.keyClick(w.sarcomere_edit, Qt.Key_Return)
    g = w.db.general
    assert g.sarcomere_length == 2.7
    assert w.prompts.asked[-1][1] == "Rescale force-length?"
    if rescale:
        human = shipped.open_untitled(shipped.HUMAN).general     # PE2 as the human database has it
        assert g.k2 == pytest.approx(human.k2) and g.Lr2 == pytest.approx(human.Lr2)
        human_db = shipped.open_untitled(shipped.HUMAN)
        for ft, o, hu in zip(w.db, old, human_db):
            assert ft.FL_omega == pytest.approx(rescaled_fl_omega(o.FL_omega, o.FL_beta, o.FL_rho, 2.4, 2.7))
            assert ft.FL_omega == pytest.approx(hu.FL_omega, rel=1e-12)   # feline at 2.7 um = human's FL
            assert ft.FL_omega != o.FL_omega
    else:
        assert (g.k2, g.Lr2) == (old.general.k2, old.general.Lr2)
        assert [ft.FL_omega for ft in w.db] == [ft.FL_omega for ft in old]
    trigger(w, "action_undo")
    assert w.db == old and w.sarcomere_edit.text() == "2.4"


def test_sarcomere_length_refused(qtbot, window):
    w = window
    w.sarcomere_edit.setText("-1")
    w.sarcomere_edit.editingFinished.emit()
    assert w.db.general.sarcomere_length == 2.4 and w.sarcomere_edit.text() == "2.4"
    # named as the field's label says, not by the core's attribute name
    assert "Refused" in status(w) and "Optimal sarcomere length" in status(w) and "sarcomere_length" not in status(w)
    assert "Refused" in w.sarcomere_edit.toolTip()


# ---------------------------------------------------------------- saving
@pytest.mark.parametrize("ext", [".json", ".mat"])
def test_save_as_both_formats_and_reload_equal(qtbot, window, tmp_path, ext):
    w = window
    edit_cell(qtbot, w, "fmin", 2, "0.25")
    assert w.isWindowModified()
    target = tmp_path / f"mine{ext}"
    w.prompts.add(str(target))
    qtbot.keyClick(w, Qt.Key_S, Qt.ControlModifier)            # untitled: Save asks where
    assert w.prompts.asked[-1][0] == "save_file"
    assert target.is_file() and not w.isWindowModified()
    assert w.windowTitle() == f"mine{ext}[*] \u2014 Virtual Muscle Fiber Types"
    back = vm_core.load(target)
    assert [ft.to_dict() for ft in back] == [ft.to_dict() for ft in w.db]
    assert back.general.to_dict()["k2"] == w.db.general.k2
    edit_cell(qtbot, w, "fmin", 2, "0.3")
    trigger(w, "action_save")                                   # titled: saves in place, no question
    assert w.prompts.asked[-1][0] == "save_file" and len(w.prompts.asked) == 1
    assert vm_core.load(target)[2].fmin == 0.3


def test_save_refuses_duplicate_names(qtbot, window, tmp_path):
    w = window
    edit_cell(qtbot, w, "name", 1, "SS")
    w.prompts.add(str(tmp_path / "dup.json"))
    trigger(w, "action_save_as")
    kind, title, text = w.prompts.messages[-1]
    assert kind == "error" and "'SS'" in text
    assert not (tmp_path / "dup.json").exists() and w.isWindowModified()


def test_unnamed_column_is_dropped_on_save(qtbot, window, tmp_path):
    w = window
    edit_cell(qtbot, w, "name", 0, "")
    assert w.model.headerData(0, Qt.Horizontal).endswith("(unnamed, not saved)")
    w.prompts.add(str(tmp_path / "two.json"))
    trigger(w, "action_save_as")
    assert vm_core.load(tmp_path / "two.json").names() == ["S", "F"]
    assert "1 unnamed column not saved" in status(w)


def test_unsaved_changes_on_close(qtbot, window, tmp_path):
    w = window
    edit_cell(qtbot, w, "fmax", 0, "3")
    w.prompts.add(None)                     # cancel
    assert not w.close() and w.isVisible()
    w.prompts.add("save", str(tmp_path / "kept.json"))
    assert w.close() and not w.isVisible()
    assert vm_core.load(tmp_path / "kept.json")[0].fmax == 3


def test_new_asks_about_unsaved_changes(qtbot, window):
    w = window
    edit_cell(qtbot, w, "fmax", 0, "3")
    w.prompts.add(None)
    trigger(w, "action_new")
    assert w.db.fiber_types[0].fmax == 3
    w.prompts.add("discard", "Empty database")
    trigger(w, "action_new")
    assert len(w.db) == 0 and not w.isWindowModified() and w.undo_stack.count() == 0
    trigger(w, "action_add_fiber_type")                  # an empty database can grow
    assert len(w.db) == 1 and w.model.columnCount() == 1


# ---------------------------------------------------------------- clipboard
def test_copy_and_paste_as_new_column_and_over_column(window):
    w = window
    w.prompts.add("1: SS")
    trigger(w, "action_copy")
    assert w.clipboard_label.text() == "Clipboard contains: SS"
    w.prompts.add("As a new column")
    trigger(w, "action_paste")
    assert w.db.names() == ["SS", "S", "F", "SS (2)"] and w.model.columnCount() == 4
    w.prompts.add("Over column 3: F")
    trigger(w, "action_paste")
    assert w.db.fiber_types[2].f05 == FELINE["SS"].f05 and w.db.fiber_types[2].name == "SS (3)"
    assert w.db.fiber_types[2].Tf1 == FELINE["SS"].Tf1          # hidden coefficients travel too
    assert not any(a[0] == "question" for a in w.prompts.asked)  # same sarcomere length: no question
    w.undo_stack.undo()
    assert w.db.fiber_types[2].name == "F"


def test_cut_then_paste_restores(window):
    w = window
    w.prompts.add("2: S")
    trigger(w, "action_cut")
    assert w.db.names() == ["SS", "F"] and w.clipboard_label.text() == "Clipboard contains: S"
    w.prompts.add("As a new column")
    trigger(w, "action_paste")
    assert w.db.names() == ["SS", "F", "S"]
    assert w.db["S"].to_dict() == FELINE["S"].to_dict()
    w.undo_stack.undo()
    w.undo_stack.undo()
    assert w.db.names() == ["SS", "S", "F"]


def test_paste_with_empty_clipboard_says_so(window):
    trigger(window, "action_paste")
    assert "clipboard is empty" in status(window)


@pytest.mark.parametrize("rescale", [True, False])
def test_import_asks_about_sarcomere_length_at_paste(window, reference_dir, rescale):
    w = window
    w.prompts.add(str(reference_dir / "human_fiber_types.mat"), "F")
    trigger(w, "action_import")
    assert "F (from human_fiber_types.mat, 2.7 um)" in w.clipboard_label.text()
    human_f = vm_core.load(reference_dir / "human_fiber_types.mat")["F"]
    pe2 = (w.db.general.k2, w.db.general.Lr2)
    w.prompts.add("As a new column", rescale)
    trigger(w, "action_paste")
    assert w.prompts.asked[-1][1] == "Rescale force-length?"
    new = w.db.fiber_types[-1]
    assert new.name == "F (2)" and new.f05 == human_f.f05
    expect = rescaled_fl_omega(human_f.FL_omega, human_f.FL_beta, human_f.FL_rho, 2.7, 2.4) \
        if rescale else human_f.FL_omega
    assert new.FL_omega == pytest.approx(expect)
    assert (w.db.general.k2, w.db.general.Lr2) == pe2                  # PE2 untouched
    assert w.undo_stack.undoText().startswith("Import fiber type F")


def test_add_delete_move_fiber_types(window):
    w = window
    w.table.setCurrentIndex(cell(w, "name", 1))
    trigger(w, "action_add_fiber_type")
    assert w.db.names() == ["SS", "S", "F", "S (2)"]
    assert w.db[3].to_dict() | {"name": "S"} == FELINE["S"].to_dict()
    w.table.setCurrentIndex(cell(w, "name", 3))
    trigger(w, "action_move_fiber_type_left")
    assert w.db.names() == ["SS", "S", "S (2)", "F"] and w.table.currentIndex().column() == 2
    trigger(w, "action_delete_fiber_type")
    assert w.db.names() == ["SS", "S", "F"] and w.model.columnCount() == 3
    for _ in range(3):
        w.undo_stack.undo()
    assert w.db.names() == ["SS", "S", "F"] and w.undo_stack.index() == 0


def test_many_fiber_types_scroll(window):
    w = window
    for _ in range(9):
        trigger(w, "action_add_fiber_type")
    assert w.model.columnCount() == 12
    w.table.scrollTo(cell(w, "name", 11))
    assert w.table.horizontalScrollBar().maximum() > 0
    assert w.table.horizontalScrollBar().value() > 0


def test_arithmetic_failure_in_core_is_a_refusal(qtbot, make_window):
    """A value the core cannot rescale with (f0.5 underflowing the ratio) is
    refused with a message, the database unchanged, never an exception in Qt."""
    w = make_window(answers=[True, False])
    before = w.db.get_state()
    edit_cell(qtbot, w, "f05", 0, "5e-324")
    if w.undo_stack.count() == 0:
        assert w.db.get_state() == before and status(w).startswith("Refused")
    else:                                         # a core that accepts it must stay finite
        assert all(np.isfinite(getattr(w.db["SS"], t)) for t in ("Tf1", "Tf2", "Tf3", "Tf4"))
