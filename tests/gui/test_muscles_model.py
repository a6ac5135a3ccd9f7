"""vm-muscles with the real simulator: preview forces, strategy and outputs,
export run in a fresh interpreter without the databases, rebuild."""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

import vm_core
from vm_core import protocols, shipped

from .muscles_helpers import column, edit_cell, make_window


@pytest.fixture
def tmp_db(tmp_path):
    """The sample muscles and human fiber types copied to a temporary folder."""
    shutil.copy(shipped.path(shipped.HUMAN), tmp_path / shipped.HUMAN)
    shutil.copy(shipped.path(shipped.SAMPLE_MUSCLES), tmp_path / shipped.SAMPLE_MUSCLES)
    return tmp_path / shipped.SAMPLE_MUSCLES


def test_real_preview_matches_core_protocol(qtbot):
    w = make_window(qtbot)
    w.select_rows([0])
    w.preview.protocol.setCurrentIndex(w.preview.protocol.findData("twitch"))
    assert w.wait_for_idle()
    (c,) = w.preview.last_result["curves"]
    ref = protocols.run(vm_core.build_model(w.mdb, "Brachialis"), "twitch")
    np.testing.assert_allclose(c["y"], ref.force, rtol=0, atol=1e-9)
    # an edit changes the drawn force
    edit_cell(qtbot, w.table, 0, column(w, "mass"), "280")
    assert w.wait_for_idle()
    assert w.preview.last_result["curves"][0]["y"].max() == pytest.approx(2 * ref.force.max(), rel=0.05)


def test_real_preview_sweep_and_fes(qtbot):
    w = make_window(qtbot)
    w.select_rows([w.mdb.index("Brachialis")])
    w.strategy_actions["intramuscular-fes"].trigger()
    assert w.mdb.recruitment == "intramuscular-fes"
    assert "lumps" in w.statusBar().currentMessage()
    w.preview.protocol.setCurrentIndex(w.preview.protocol.findData("force-length"))
    assert w.wait_for_idle()
    r = w.preview.last_result
    assert "error" not in r, r.get("error")
    assert r["xlabel"] == ("Fascicle length", "L0") and len(r["curves"][0]["x"]) > 10


def test_strategy_and_outputs_exported_and_run_without_databases(qtbot, tmp_db, tmp_path):
    w = make_window(qtbot)
    w.prompts.add(str(tmp_db))
    w.act_open.trigger()
    w.strategy_actions["natural-continuous"].trigger()
    w.output_actions["activation"].trigger()
    w.output_actions["fascicle_length"].trigger()
    assert w.mdb.recruitment == "natural-continuous"
    assert w.mdb.outputs == ["activation", "fascicle_length"]
    w.select_rows([0])
    w.preview.protocol.setCurrentIndex(w.preview.protocol.findData("tetanus"))
    assert w.wait_for_idle()
    preview_force = w.preview.last_result["curves"][0]["y"]
    assert [c["label"] for c in w.preview.last_result["extra"]] == [
        "Brachialis: activation", "Brachialis: fascicle length (L0)"]
    out = tmp_path / "out"
    out.mkdir()
    model_file = out / "brachialis.model.json"
    w.prompts.add(str(model_file))
    w.act_export.trigger()
    assert model_file.exists(), w.prompts.messages
    doc = json.loads(model_file.read_text())
    assert "natural-continuous" in json.dumps(doc) and "fascicle_length" in json.dumps(doc)
    # the databases are removed; the fresh interpreter must not read any
    os.remove(tmp_db)
    os.remove(tmp_path / shipped.HUMAN)
    script = (
        "import sys, numpy as np, vm_core, vm_core.io\n"
        "def refuse(*a, **k): raise RuntimeError('a database was read')\n"
        "vm_core.load = vm_core.io.load = vm_core.io.load_fiber_types = refuse\n"
        "from vm_core import protocols\n"
        "m = vm_core.load_model(sys.argv[1])\n"
        "r = protocols.run(m, 'tetanus')\n"
        "np.save(sys.argv[2], np.vstack([r.force, r.activation, r.fascicle_length]))\n"
        "print(m.strategy, ','.join(m.outputs))\n")
    res = subprocess.run([sys.executable, "-c", script, str(model_file), str(out / "f.npy")], cwd=out,
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    assert res.stdout.split() == ["natural-continuous", "activation,fascicle_length"]
    got = np.load(out / "f.npy")
    np.testing.assert_allclose(got[0], preview_force, rtol=0, atol=1e-9 * max(1.0, preview_force.max()))


def test_export_several_muscles_and_save_check_before_export(qtbot, tmp_path):
    w = make_window(qtbot)
    edit_cell(qtbot, w.table, 0, column(w, "ft:S"), "0.7")      # fractions sum to 1.2
    w.select_rows([0, 4])
    model_file = tmp_path / "two.json"
    w.prompts.add("Rescale", str(model_file))
    w.act_export.trigger()
    assert vm_core.model.model_names(model_file) == ["Brachialis", "Song App E"]
    assert w.mdb.muscles[0].alloc["S"].fraction == pytest.approx(0.7 / 1.2)
    # cancel at the check: nothing written
    edit_cell(qtbot, w.table, 0, column(w, "ft:S"), "0.9")
    w.select_rows([0])
    w.prompts.add("Cancel")
    other = tmp_path / "none.json"
    w.act_export.trigger()
    assert not other.exists() and w.prompts.asked[-1][0] == "choice"


def test_rebuild_existing_model_reports(qtbot, tmp_path):
    w = make_window(qtbot)
    mdb = w.mdb
    other = vm_core.load(shipped.path(shipped.SAMPLE_MUSCLES))
    other.muscles[1].name = "Not here"
    model_file = tmp_path / "m.json"
    vm_core.model.export_models(other, ["Brachialis", "Not here"], model_file, recruitment="natural-discrete")
    f_before = vm_core.load_model(model_file, muscle="Brachialis").f0
    edit_cell(qtbot, w.table, 0, column(w, "mass"), "280")
    w.strategy_actions["natural-continuous"].trigger()
    w.prompts.add(str(model_file))
    w.act_rebuild.trigger()
    text = w.prompts.messages[-1][2]
    assert "Rebuilt: Brachialis" in text and "Not here" in text
    m = vm_core.load_model(model_file, muscle="Brachialis")
    assert m.f0 == pytest.approx(2 * f_before) and m.strategy == "natural-continuous"
    assert vm_core.load_model(model_file, muscle="Not here").strategy == "natural-discrete"
    assert mdb is w.mdb


def test_distribution_thresholds_of_natural_strategy(qtbot):
    w = make_window(qtbot)
    d = w.distribute(0)
    order, thr = d.bars()
    spec = vm_core.model.from_database(w.mdb, "Brachialis", recruitment=w.mdb.recruitment)
    assert thr == pytest.approx(spec.unit_threshold)
    assert [u for _f, u in order] == pytest.approx(spec.unit_pcsa)
    d.close()


def test_distribution_thresholds_of_continuous_and_fes(qtbot):
    w = make_window(qtbot)
    i = w.mdb.index("Soleus")
    w.strategy_actions["natural-continuous"].trigger()
    d = w.distribute(i)
    order, thr = d.bars()
    lumped = vm_core.model.from_database(w.mdb, "Soleus", recruitment="natural-continuous")
    assert sorted(set(thr)) == pytest.approx(sorted(lumped.unit_threshold))
    assert [f for f, _u in order][:10] == ["SS"] * 10 and thr[0] == pytest.approx(0.001)
    w.strategy_actions["intramuscular-fes"].trigger()
    assert d.bars()[1] is None and "lumps" in d.note.text()
    d.close()
