"""Exported model files: self-contained, runnable in a fresh interpreter, rebuildable."""
import json
import os
import shutil
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import vm_core
from vm_core import shipped
from vm_core.errors import FileFormatError
from vm_core.model import ModelError


@pytest.fixture
def sample():
    return shipped.open_untitled(shipped.SAMPLE_MUSCLES)


def _trace(n=600):
    t = np.arange(n) * 1e-3
    u = np.clip((t - 0.1) / 0.2, 0, 1)
    return t, u


def test_export_holds_full_precision_constants(sample, tmp_path):
    p = tmp_path / "b.json"
    vm_core.export_models(sample, ["Brachialis"], p, recruitment="natural-continuous")
    doc = json.loads(p.read_text())
    assert doc["format"] == "virtual-muscle/model" and len(doc["muscles"]) == 1
    entry = doc["muscles"][0]
    assert entry["strategy"] == "natural-continuous"
    s = next(t for t in entry["types"] if t["name"] == "S")
    assert s["Tf1"] == sample.fiber_type_db["S"].Tf1  # 34.28333333333334, not rounded
    assert entry["general"]["kT"] == 0.0047


def test_exported_model_runs_in_fresh_interpreter_without_databases(sample, tmp_path):
    work = tmp_path / "w"
    work.mkdir()
    ft = work / "human.json"
    sample.fiber_type_db.save(ft)
    sample.fiber_type_db.path = str(ft)
    mpath = work / "muscles.json"
    sample.save(mpath)
    model_file = tmp_path / "model.json"
    vm_core.export_models(vm_core.load(mpath), ["Brachialis", "Soleus"], model_file)
    shutil.rmtree(work)
    t, u = _trace()
    L = 0.1413 * np.ones_like(t)
    here = vm_core.load_model(model_file, "Soleus").simulate(t, L * 2, u).force
    code = textwrap.dedent(f"""
        import numpy as np, vm_core
        t = np.arange(600) * 1e-3
        u = np.clip((t - 0.1) / 0.2, 0, 1)
        r = vm_core.load_model({str(model_file)!r}, muscle="Soleus").simulate(t, 0.2826 * np.ones_like(t), u)
        np.save({str(tmp_path / 'f.npy')!r}, r.force)
    """)
    env = dict(os.environ)
    subprocess.run([sys.executable, "-c", code], check=True, cwd=tmp_path, env=env, timeout=300)
    np.testing.assert_allclose(np.load(tmp_path / "f.npy"), here, rtol=0, atol=1e-9)


def test_load_model_needs_a_name_for_several(sample, tmp_path):
    p = tmp_path / "m.json"
    vm_core.export_models(sample, ["Brachialis", "Soleus"], p)
    with pytest.raises(ModelError, match="Brachialis, Soleus"):
        vm_core.load_model(p)
    with pytest.raises(ModelError, match="no muscle 'X'"):
        vm_core.load_model(p, "X")
    assert vm_core.load_model(p, "Soleus").name == "Soleus"


def test_model_file_and_database_kinds_are_told_apart(sample, tmp_path):
    p = tmp_path / "m.json"
    vm_core.export_models(sample, ["Brachialis"], p)
    with pytest.raises(FileFormatError, match="load_model"):
        vm_core.load(p)
    with pytest.raises(FileFormatError, match="vm_core.load"):
        vm_core.load_model(shipped.path(shipped.SAMPLE_MUSCLES))
    (tmp_path / "bad.json").write_text("{ truncated")
    with pytest.raises(FileFormatError):
        vm_core.load_model(tmp_path / "bad.json")


def test_export_refuses_invalid_muscles(sample, tmp_path):
    sample.fiber_type_db["F"].Tf3 = 0
    with pytest.raises(ModelError, match="Tf3"):
        vm_core.export_models(sample, ["Brachialis"], tmp_path / "m.json")
    assert not (tmp_path / "m.json").exists()


def test_rebuild_regenerates_matching_names_and_keeps_the_rest(sample, tmp_path):
    p = tmp_path / "m.json"
    vm_core.export_models(sample, ["Brachialis", "Soleus"], p, recruitment="natural-discrete")
    other = shipped.open_untitled(shipped.SAMPLE_MUSCLES)
    other.set_muscle_field(other.index("Brachialis"), "mass", 200)
    del other.muscles[other.index("Soleus")]
    report = vm_core.rebuild_models(p, other, recruitment="natural-continuous")
    assert report == {"rebuilt": ["Brachialis"], "kept": ["Soleus"]}
    b = vm_core.load_model(p, "Brachialis")
    s = vm_core.load_model(p, "Soleus")
    assert b.strategy == "natural-continuous" and b.spec.muscle["mass"] == 200
    assert s.strategy == "natural-discrete"
