"""vm-muscles: Model > Export as FMU... and Rebuild Existing Model on an FMU.

The compiler is hidden here (a source FMU, no compile wait); the FMU's
binary and its numbers are checked in tests/core/test_fmu.py."""
from __future__ import annotations

import zipfile

import pytest

from vm_core.model import fmu

from .muscles_helpers import column, edit_cell, make_window

fmpy = pytest.importorskip("fmpy")


@pytest.fixture
def no_compiler(tmp_path, monkeypatch):
    empty = tmp_path / "no-bin"
    empty.mkdir()
    monkeypatch.setenv("PATH", str(empty))
    monkeypatch.setenv("CC", str(empty / "cc"))
    assert fmu.find_compiler() is None


def test_export_as_fmu_writes_the_selected_muscle(qtbot, tmp_path, no_compiler):
    from fmpy import read_model_description
    from fmpy.validation import validate_fmu
    w = make_window(qtbot)
    w.strategy_actions["intramuscular-fes"].trigger()
    w.output_actions["force_f0"].trigger()
    w.select_rows([w.mdb.index("Song App E")])
    path = tmp_path / "song.fmu"
    w.prompts.add(str(path))
    w.act_export_fmu.trigger()
    assert path.is_file(), w.prompts.messages
    assert validate_fmu(str(path)) == []
    md = read_model_description(str(path))
    assert md.coSimulation.modelIdentifier == "Song_App_E"
    names = [v.name for v in md.modelVariables]
    assert "frequency" in names and "force_f0" in names and "fascicle_length" not in names
    # no compiler: the user is told how to build the binary
    kind, title, text = w.prompts.messages[-1]
    assert kind == "info" and "source FMU" in text and "-o binaries/linux64/Song_App_E.so" in text
    assert "sources only" in w.statusBar().currentMessage()


def test_export_as_fmu_asks_for_one_muscle_when_several_are_selected(qtbot, tmp_path, no_compiler):
    w = make_window(qtbot)
    w.select_rows([0, 1])
    first, second = w.mdb.muscles[0].name, w.mdb.muscles[1].name
    path = tmp_path / "one.fmu"
    w.prompts.add(second, str(path))
    w.act_export_fmu.trigger()
    assert w.prompts.asked[0][0] == "item" and "one muscle" in w.prompts.asked[0][2]
    assert fmu.fmu_muscle_name(path) == second != first


def test_rebuild_existing_model_accepts_an_fmu(qtbot, tmp_path, no_compiler):
    w = make_window(qtbot)
    path = tmp_path / "b.fmu"
    old = fmu.export_fmu(w.mdb, "Brachialis", path, compiler=None)
    edit_cell(qtbot, w.table, 0, column(w, "mass"), "280")
    w.prompts.add(str(path))
    w.act_rebuild.trigger()
    info = [m for m in w.prompts.messages if m[1] == "Rebuild existing model"]
    assert info and "Rebuilt: Brachialis" in info[-1][2]
    with zipfile.ZipFile(path) as z:
        assert "280.0" in z.read("sources/model_data.c").decode()
    assert fmpy.read_model_description(str(path)).guid != old.guid


def test_rebuild_refuses_a_foreign_fmu_with_a_message(qtbot, tmp_path):
    w = make_window(qtbot)
    bad = tmp_path / "other.fmu"
    with zipfile.ZipFile(bad, "w") as z:
        z.writestr("modelDescription.xml", "<fmiModelDescription/>")
    before = bad.read_bytes()
    w.prompts.add(str(bad))
    w.act_rebuild.trigger()
    kind, title, text = w.prompts.messages[-1]
    assert kind == "error" and str(bad) in text and "not an FMU written by Virtual Muscle" in text
    assert bad.read_bytes() == before
