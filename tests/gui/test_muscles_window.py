"""vm-muscles main window: opening, editing cells, refusals, undo, title."""
from __future__ import annotations

import shutil

import pytest
from PySide6.QtCore import Qt

import vm_core
from vm_core import shipped

from .muscles_helpers import cell, close_window, column, edit_cell, make_window


def fake_compute(job):
    import numpy as np
    t = np.linspace(0, 1, 50)
    curves = [{"muscle": n, "strategy": s, "label": n, "x": t, "y": t * (k + 1)}
              for k, n in enumerate(job["names"]) for s in job["strategies"]]
    return {"curves": curves, "extra": [], "notes": []}


@pytest.fixture
def win(qtbot):
    w = make_window(qtbot, compute=fake_compute)
    yield w
    close_window(w)


def test_opens_untitled_sample(win):
    assert win.mdb.path is None
    assert win.windowTitle() == "untitled.json[*] — Virtual Muscle Muscles"
    assert not win.isWindowModified()
    assert win.model.rowCount() == len(win.mdb.muscles) == 7
    heads = [win.model.headerData(c, Qt.Horizontal) for c in range(win.model.columnCount())]
    assert heads[-3:] == ["SS\n(PCSA/units)", "S\n(PCSA/units)", "F\n(PCSA/units)"]
    assert cell(win, 0, "ft:S") == "0.5/2"
    assert "human_fiber_types.json" in win.ft_label.text()


def test_open_original_mat_from_menu(qtbot, reference_dir, win):
    win.prompts.add(str(reference_dir / "sample_muscles_original_layout.mat"))
    win.act_open.trigger()
    assert win.mdb.names()[:2] == ["Brachialis", "Song App E"]
    assert win.model.rowCount() == 5
    assert "human_fiber_types.mat" in win.ft_label.text()
    assert win.windowTitle().startswith("sample_muscles_original_layout.mat[*]")
    assert str(reference_dir / "sample_muscles_original_layout.mat") in win.recent.paths()


def test_open_asks_for_missing_fiber_type_file(qtbot, tmp_path, reference_dir, win):
    src = tmp_path / "alone.mat"
    shutil.copy(reference_dir / "sample_muscles_original_layout.mat", src)
    win.prompts.add(str(src), str(reference_dir / "human_fiber_types.mat"))
    win.act_open.trigger()
    assert [m for k, _t, m in win.prompts.messages if k == "warning"]
    assert win.model.rowCount() == 5
    assert win.mdb.fiber_type_db.path.endswith("human_fiber_types.mat")


@pytest.mark.parametrize("key,text,expect", [
    ("name", "Brachialis X", "Brachialis X"), ("mass", "150", 150.0), ("L0", "10", 10.0),
    ("L0T", "6", 6.0), ("Lpath", "18", 18.0), ("Ur", "0.7", 0.7)])
def test_edit_each_field_updates_derived(qtbot, win, key, text, expect):
    before = win.mdb.derived(0)
    edit_cell(qtbot, win.table, 0, column(win, key), text)
    assert getattr(win.mdb.muscles[0], key) == expect
    after = win.mdb.derived(0)
    for k in ("pcsa", "f0", "lmax"):
        assert cell(win, 0, k) == f"{getattr(after, k):.4g}"
    changed = {"mass": ("pcsa", "f0"), "L0": ("pcsa", "f0", "lmax"), "L0T": ("lmax",), "Lpath": ("lmax",)}
    for k in changed.get(key, ()):
        assert getattr(after, k) != getattr(before, k)
    assert win.isWindowModified()
    assert win.windowTitle() == "untitled.json[*] — Virtual Muscle Muscles"


def test_empty_L0T_becomes_0_1(qtbot, win):
    edit_cell(qtbot, win.table, 0, column(win, "L0T"), "")
    assert win.mdb.muscles[0].L0T == 0.1


@pytest.mark.parametrize("key,text", [("mass", "abc"), ("mass", "nan"), ("L0", "-3"), ("Ur", "1.5"),
                                      ("ft:S", "0.5/2.5"), ("ft:F", "0.4/0"), ("ft:S", "1.2/3")])
def test_bad_input_refused_old_value_kept(qtbot, win, key, text):
    old = cell(win, 0, key)
    state = win.mdb.muscles[0].to_dict()
    edit_cell(qtbot, win.table, 0, column(win, key), text)
    assert cell(win, 0, key) == old
    assert win.mdb.muscles[0].to_dict() == state
    assert "refused" in win.statusBar().currentMessage()
    assert (0, key) in win.model.invalid
    bg = win.model.data(win.model.index(0, column(win, key)), Qt.BackgroundRole)
    assert bg is not None
    assert not win.isWindowModified()
    assert win.undo_stack.count() == 0


def test_derived_columns_read_only(win):
    for k in ("pcsa", "f0", "lmax"):
        assert not (win.model.flags(win.model.index(0, column(win, k))) & Qt.ItemIsEditable)


def test_fraction_units_text_apportions_default(qtbot, win):
    edit_cell(qtbot, win.table, 0, column(win, "ft:S"), "0.5/4")
    a = win.mdb.muscles[0].alloc["S"]
    assert a.n_units == 4 and a.method == "default"
    r = win.mdb.rank("S")
    assert a.units == pytest.approx([0.5 * (r + k) / sum(r + i for i in range(1, 5)) for k in range(1, 5)])
    assert cell(win, 0, "ft:S") == "0.5/4"


def test_undo_redo_and_clean_title(qtbot, win):
    edit_cell(qtbot, win.table, 1, column(win, "mass"), "99")
    assert win.isWindowModified()
    win.act_undo.trigger()
    assert win.mdb.muscles[1].mass == 82
    assert cell(win, 1, "mass") == "82"
    assert not win.isWindowModified()
    win.act_redo.trigger()
    assert win.mdb.muscles[1].mass == 99
    assert win.isWindowModified()


def test_fiber_type_parameters_button_launches_fibertypes(qtbot, win):
    qtbot.mouseClick(win.params.button, Qt.LeftButton)
    argv = win.launcher.launched[-1]
    assert argv[1:3] == ["-m", "vm_gui.fibertypes.app"]
    assert argv[-1] == win.mdb.fiber_type_db.path
    assert "31.8" in win.params.labels["specific_tension"].text()


def test_specific_tension_change_reloads_and_f0_follows(qtbot, tmp_path, win):
    ftdb = vm_core.load(shipped.path(shipped.HUMAN))
    p = tmp_path / "human.json"
    ftdb.save(p)
    win.select_fiber_type_db(str(p))
    f0 = win.mdb.derived(0).f0
    ftdb.general.specific_tension = 2 * ftdb.general.specific_tension
    ftdb.save(p)
    win.act_reload_ft.trigger()
    assert win.mdb.derived(0).f0 == pytest.approx(2 * f0)
    assert cell(win, 0, "f0") == f"{2 * f0:.4g}"
    assert "63.6" in win.params.labels["specific_tension"].text()


def test_help_texts(win):
    texts = []
    for a in (win.act_help_props, win.act_help_apportion, win.act_help_strategies, win.act_help_equations,
              win.act_about):
        a.trigger()
    for key, w in win.help_windows.items():
        assert w.isVisible()
        texts.append(w.browser.toPlainText())
        w.close()
    assert sorted(win.help_windows) == ["about", "apportioning", "equations", "properties", "strategies"]
    text = " ".join(texts)
    for word in ("Muscle name", "Lpath", "Ur", "geometric", "Natural Discrete (Brown & Cheng)",
                 "Natural Continuous", "Intramuscular FES", "stimulus frequency", "Force-length", "Version"):
        assert word in text


def test_fiber_type_parameters_window(qtbot, win):
    win.act_params.trigger()
    (d,) = [x for x in win.secondary_windows if type(x).__name__ == "FiberTypeParamsDialog"]
    assert d.edits["specific_tension"].text() == "31.8" and d.edits["cT"].text() == "27.8"
    assert "0.01" in d.values["viscosity"].text()
    assert "shipped" in d.source.text()
    qtbot.mouseClick(d.button, Qt.LeftButton)
    assert win.launcher.launched[-1][-1] == win.mdb.fiber_type_db.path
    d.close()


def test_fiber_type_file_saved_elsewhere_is_followed(qtbot, tmp_path, win):
    ftdb = vm_core.load(shipped.path(shipped.HUMAN))
    p = tmp_path / "human.json"
    ftdb.save(p)
    win.select_fiber_type_db(str(p))
    f0 = win.mdb.derived(0).f0
    ftdb.general.specific_tension = 3 * ftdb.general.specific_tension
    ftdb.save(p)                         # as vm-fibertypes would (atomic replace)
    qtbot.waitUntil(lambda: win.mdb.derived(0).f0 == pytest.approx(3 * f0), timeout=20000)
    assert cell(win, 0, "f0") == f"{3 * f0:.4g}"
    win.act_undo.trigger()               # the reload is an undoable edit
    assert win.mdb.derived(0).f0 == pytest.approx(f0)


def test_keyboard_shortcuts(qtbot, win):
    win.activateWindow()
    qtbot.waitUntil(lambda: win.isActiveWindow(), timeout=5000)
    win.table.setFocus()
    win.table.setCurrentIndex(win.model.index(0, 1))
    qtbot.keyClick(win.table, Qt.Key_M, Qt.ControlModifier | Qt.ShiftModifier)   # Add Muscle
    assert win.model.rowCount() == 8 and win.mdb.muscles[1].name == ""
    qtbot.keyClick(win.table, Qt.Key_Z, Qt.ControlModifier)                      # Undo
    assert win.model.rowCount() == 7
    # typing in a cell starts editing it; Enter commits
    win.table.setCurrentIndex(win.model.index(2, column(win, "Ur")))
    qtbot.keyClicks(win.table, "0")
    from PySide6.QtWidgets import QApplication, QLineEdit
    ed = QApplication.focusWidget()
    assert isinstance(ed, QLineEdit)
    qtbot.keyClicks(ed, ".7")
    qtbot.keyClick(ed, Qt.Key_Return)
    QApplication.processEvents()
    assert win.mdb.muscles[2].Ur == 0.7
