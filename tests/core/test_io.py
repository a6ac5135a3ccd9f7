"""Files: original .mat layouts (SPEC 6), native JSON, bad files, atomic saves."""
import json
import os
import shutil
from pathlib import Path

import numpy as np
import pytest
import scipy.io as sio

import vm_core
from vm_core import shipped
from vm_core.errors import FiberTypeFileNotFound, FileFormatError


@pytest.mark.parametrize("name", ["feline", "human"])
def test_fiber_mat_round_trip_exact(reference_dir, tmp_path, name):
    src = reference_dir / f"{name}_fiber_types.mat"
    db = vm_core.load(src)
    assert db.load_report == []
    db.save(tmp_path / "out.mat")
    back = vm_core.load(tmp_path / "out.mat")
    assert back.get_state() == db.get_state()
    # field by field against the original file, with ==
    orig = sio.loadmat(src)["Fiber_Type_Database"]
    new = sio.loadmat(tmp_path / "out.mat")["Fiber_Type_Database"]
    assert orig.dtype.names == new.dtype.names
    for k in range(orig.shape[1]):
        for f in orig.dtype.names:
            a, b = orig[0, k][f], new[0, k][f]
            if a.dtype.kind in "US":
                assert [r.rstrip() for r in a] == [r.rstrip() for r in b]
            else:
                assert float(a.ravel()[0]) == float(b.ravel()[0])
                assert b.dtype == np.float64
    go = sio.loadmat(src)["FTD_General_Parameters"][0, 0]
    gn = sio.loadmat(tmp_path / "out.mat")["FTD_General_Parameters"][0, 0]
    assert go.dtype.names == gn.dtype.names


def test_comments_kept(reference_dir, tmp_path):
    human = vm_core.load(reference_dir / "human_fiber_types.mat")
    assert human["SS"].comments == "'super-slow'\n(e.g. soleus)"
    feline = vm_core.load(reference_dir / "feline_fiber_types.mat")
    rows = feline.general.comments.split("\n")
    assert len(rows) == 5 and rows[3] == "" and rows[0].startswith(" - Soleus")
    feline["S"].comments = "one row with trailing spaces   "
    feline.save(tmp_path / "c.mat")
    back = vm_core.load(tmp_path / "c.mat")
    assert back["S"].comments == "one row with trailing spaces   "
    assert back.general.comments == feline.general.comments
    raw = sio.loadmat(tmp_path / "c.mat")["FTD_General_Parameters"][0, 0]["Comments"]
    assert raw.shape[0] == 5 and len(set(len(r) for r in raw)) == 1


def test_json_round_trip_and_stable(tmp_path):
    db = shipped.open_untitled(shipped.FELINE)
    db.save(tmp_path / "a.json")
    back = vm_core.load(tmp_path / "a.json")
    assert back == db
    back.save(tmp_path / "b.json")
    assert (tmp_path / "a.json").read_text() == (tmp_path / "b.json").read_text()
    back["S"].set("af", 0.57)
    back.save(tmp_path / "c.json")
    import difflib
    diff = [l for l in difflib.unified_diff((tmp_path / "a.json").read_text().splitlines(),
                                            (tmp_path / "c.json").read_text().splitlines(), n=0)
            if l.startswith(("+ ", "- ", "+\t", "-\t")) or (l[:1] in "+-" and not l.startswith(("+++", "---")))]
    assert len(diff) == 2 and '"af": 0.57' in diff[1]
    obj = json.loads((tmp_path / "a.json").read_text())
    assert obj["format"] == "virtual-muscle/fiber-types" and obj["version"] == 1


def test_full_float_precision(tmp_path):
    db = shipped.open_untitled(shipped.HUMAN)
    db["S"].Tf1 = 1 / 3
    db.save(tmp_path / "p.json")
    db.save(tmp_path / "p.mat")
    assert vm_core.load(tmp_path / "p.json")["S"].Tf1 == 1 / 3
    assert vm_core.load(tmp_path / "p.mat")["S"].Tf1 == 1 / 3


def test_sample_original_layout_reads_every_muscle(reference_dir):
    db = vm_core.load(reference_dir / "sample_muscles_original_layout.mat")
    assert db.names() == ["Brachialis", "Song App E", "FES App F", "Soleus-like", "Manual mix"]
    assert db.recruitment == "natural-discrete" and db.outputs == [] and db.comments == "generated for checks"
    sol = db["Soleus-like"]
    assert (sol.mass, sol.L0, sol.L0T, sol.Lpath, sol.Ur) == (60, 4, 25, 29.6, 0.75)
    assert sol.alloc["SS"].method == "geometric" and sol.alloc["SS"].g == 0.2
    assert sol.alloc["SS"].n_units == 6 and sum(sol.alloc["SS"].units) == pytest.approx(0.7)
    assert sol.alloc["S"].method == "equal" and sol.alloc["S"].units == pytest.approx([0.1] * 3)
    mix = db["Manual mix"]
    assert mix.alloc["S"].method == "manual" and mix.alloc["S"].n_units == 3
    assert db.fiber_type_db.names() == ["SS", "S", "F"]


def test_muscle_mat_written_has_fixture_structure(reference_dir, tmp_path):
    src = reference_dir / "sample_muscles_original_layout.mat"
    db = vm_core.load(src)
    shutil.copy(reference_dir / "human_fiber_types.mat", tmp_path)
    db.fiber_type_db.path = str(tmp_path / "human_fiber_types.mat")
    db.save(tmp_path / "m.mat")
    a, b = sio.loadmat(src), sio.loadmat(tmp_path / "m.mat")
    for var in ("Muscle_Morph", "Muscle_Model_Parameters"):
        assert a[var].dtype.names == b[var].dtype.names
        assert a[var].shape == b[var].shape
    for k in range(a["Muscle_Morph"].shape[1]):
        ea, eb = a["Muscle_Morph"][0, k], b["Muscle_Morph"][0, k]
        for f in ea.dtype.names:
            assert ea[f].shape == eb[f].shape, f
            assert ea[f].dtype.kind == eb[f].dtype.kind, f
            if ea[f].dtype.kind == "f":
                np.testing.assert_allclose(ea[f], eb[f], rtol=1e-7)
    pa, pb = a["Muscle_Model_Parameters"][0, 0], b["Muscle_Model_Parameters"][0, 0]
    for f in pa.dtype.names:
        assert pa[f].shape == pb[f].shape and pa[f].dtype.kind == pb[f].dtype.kind, f
    assert str(pb["Fiber_Type_Database_File"][0]) == "human_fiber_types.mat"
    assert str(pb["Recruitment_Type"][0]) == "Natural Discrete (s-function)"
    back = vm_core.load(tmp_path / "m.mat")
    assert back == db and back.load_report == []


@pytest.mark.parametrize("strategy", ["natural-discrete-bc", "natural-discrete", "natural-continuous",
                                      "intramuscular-fes"])
def test_muscle_round_trip_json_and_mat(strategy, tmp_path):
    db = shipped.open_untitled(shipped.SAMPLE_MUSCLES)
    db.recruitment = strategy
    db.outputs = ["activation", "fascicle_velocity"]
    db.comments = "two\nrows"
    for ext in ("json", "mat"):
        db.save(tmp_path / f"m.{ext}")
        back = vm_core.load(tmp_path / f"m.{ext}")
        assert back == db, ext
        assert back.fiber_type_db == db.fiber_type_db


def test_version3_fes_string(reference_dir, tmp_path):
    m = sio.loadmat(reference_dir / "sample_muscles_original_layout.mat")
    p = m["Muscle_Model_Parameters"]
    p[0, 0]["Recruitment_Type"] = np.array(["FES"])
    shutil.copy(reference_dir / "human_fiber_types.mat", tmp_path)
    sio.savemat(tmp_path / "old.mat", {"Muscle_Morph": m["Muscle_Morph"], "Muscle_Model_Parameters": p})
    assert vm_core.load(tmp_path / "old.mat").recruitment == "intramuscular-fes"


def test_older_fiber_file_without_pe_parameters(reference_dir, tmp_path):
    m = sio.loadmat(reference_dir / "feline_fiber_types.mat")
    ftd, gp = m["Fiber_Type_Database"], m["FTD_General_Parameters"]
    # an older layout: PE parameters live in each fiber type, general lacks them and Viscosity
    keep = [f for f in gp.dtype.names if f not in ("c1", "k1", "Lr1", "c2", "k2", "Lr2", "Viscosity")]
    g2 = np.empty((1, 1), dtype=[(f, object) for f in keep])
    for f in keep:
        g2[0, 0][f] = gp[0, 0][f]
    names = list(ftd.dtype.names) + ["c1", "k1", "Lr1", "c2", "k2", "Lr2"]
    f2 = np.empty(ftd.shape, dtype=[(f, object) for f in names])
    for k in range(ftd.shape[1]):
        for f in ftd.dtype.names:
            f2[0, k][f] = ftd[0, k][f]
        for f, v in zip(("c1", "k1", "Lr1", "c2", "k2", "Lr2"), (24, 0.05, 1.2, -0.03, -19, 0.8)):
            f2[0, k][f] = np.array([[v]], dtype=float)
    sio.savemat(tmp_path / "old.mat", {"Fiber_Type_Database": f2, "FTD_General_Parameters": g2})
    db = vm_core.load(tmp_path / "old.mat")
    g = db.general
    assert (g.c1, g.k1, g.Lr1, g.c2, g.k2, g.Lr2) == (24, 0.05, 1.2, -0.03, -19, 0.8)
    assert g.viscosity == 0.01
    assert any("Viscosity" in r for r in db.load_report)
    assert any("first fiber type" in r for r in db.load_report)


def _bad_files(tmp_path, reference_dir):
    good = (reference_dir / "human_fiber_types.mat").read_bytes()
    gj = (shipped.path(shipped.HUMAN))
    files = {
        "empty.json": b"",
        "truncated.mat": good[: len(good) // 2],
        "truncated.json": Path(gj).read_bytes()[:300],
        "garbage.mat": b"MATLAB 5.0 MAT-file" + os.urandom(300),
        "foreign.json": b'{"name": "not ours"}',
        "list.json": b"[1, 2, 3]",
        "binary.bin": os.urandom(200),
        "text.txt": b"hello world",
        "foreign.mat": None,
        "damaged.json": b'{"format": "virtual-muscle/fiber-types", "version": 1, "fiber_types": [{"name": 3, "f05": "x"}]}',
        "newer.json": b'{"format": "virtual-muscle/fiber-types", "version": 99, "fiber_types": []}',
    }
    out = []
    for name, data in files.items():
        p = tmp_path / name
        if data is None:
            sio.savemat(p, {"x": np.arange(3)})
        else:
            p.write_bytes(data)
        out.append(p)
    return out


def test_bad_files_raise_one_error_naming_file(tmp_path, reference_dir):
    for p in _bad_files(tmp_path, reference_dir):
        with pytest.raises(FileFormatError) as e:
            vm_core.load(p)
        assert str(p) in str(e.value), p.name
        assert e.value.reason


def test_model_file_points_to_load_model(tmp_path):
    p = tmp_path / "model.json"
    p.write_text('{"format": "virtual-muscle/model", "version": 1, "muscles": []}')
    with pytest.raises(FileFormatError, match="load_model"):
        vm_core.load(p)


def test_wrong_kind(reference_dir):
    with pytest.raises(FileFormatError, match="muscle database"):
        vm_core.load_fiber_types(reference_dir / "sample_muscles_original_layout.mat")
    with pytest.raises(FileFormatError, match="fiber-type database"):
        vm_core.load_muscles(reference_dir / "human_fiber_types.mat")


def test_kind_by_content_not_extension(tmp_path):
    db = shipped.open_untitled(shipped.FELINE)
    db.save(tmp_path / "x.json")
    os.rename(tmp_path / "x.json", tmp_path / "x.dat")
    assert vm_core.load(tmp_path / "x.dat") == db
    db.save(tmp_path / "y.mat")
    os.rename(tmp_path / "y.mat", tmp_path / "y.json")
    assert vm_core.load(tmp_path / "y.json") == db


def test_failed_save_leaves_file_untouched(tmp_path, monkeypatch):
    db = shipped.open_untitled(shipped.FELINE)
    target = tmp_path / "keep.json"
    db.save(target)
    before = target.read_bytes()
    db["S"].af = float("nan")  # JSON refuses NaN: the write fails midway
    with pytest.raises(ValueError):
        db.save(target)
    assert target.read_bytes() == before
    assert sorted(os.listdir(tmp_path)) == ["keep.json"]


def test_unknown_extension_refused(tmp_path):
    with pytest.raises(ValueError):
        shipped.open_untitled(shipped.FELINE).save(tmp_path / "x.txt")


def test_shipped_open_untitled_never_overwrites():
    db = shipped.open_untitled(shipped.SAMPLE_MUSCLES)
    assert db.path is None and len(db) >= 5
    assert shipped.is_shipped(shipped.path(shipped.HUMAN))
    names = db.names()
    assert "Brachialis" in names and any("Biceps" in n for n in names)
    methods = {a.method for m in db for a in m.alloc.values() if a.used}
    assert methods == {"default", "geometric", "equal", "manual"}
    assert db.save_issues() == []
    b = db["Brachialis"]
    assert b.alloc["S"].units == pytest.approx([0.21429, 0.28571], abs=1e-5)


def test_finding_fiber_type_file(reference_dir, tmp_path):
    # stored name beside the muscle file
    shutil.copy(reference_dir / "sample_muscles_original_layout.mat", tmp_path / "m.mat")
    with pytest.raises(FiberTypeFileNotFound) as e:
        vm_core.load(tmp_path / "m.mat")
    assert "human_fiber_types.mat" in str(e.value)
    db = vm_core.load(tmp_path / "m.mat", fiber_types=reference_dir / "human_fiber_types.mat")
    assert len(db) == 5
    shutil.copy(reference_dir / "human_fiber_types.mat", tmp_path)
    assert vm_core.load(tmp_path / "m.mat").fiber_type_db.names() == ["SS", "S", "F"]
    # relative path stored on save, found from another working directory
    sub = tmp_path / "sub"
    sub.mkdir()
    db = vm_core.load(tmp_path / "m.mat")
    db.save(tmp_path / "again.json")
    assert json.loads((tmp_path / "again.json").read_text())["fiber_type_database"] == "human_fiber_types.mat"
    cwd = os.getcwd()
    try:
        os.chdir(sub)
        assert len(vm_core.load(tmp_path / "again.json")) == 5
    finally:
        os.chdir(cwd)
    # an absolute stored path that moved: the base name beside the file is used
    obj = json.loads((tmp_path / "again.json").read_text())
    obj["fiber_type_database"] = "/nowhere/else/human_fiber_types.mat"
    (tmp_path / "moved.json").write_text(json.dumps(obj))
    assert len(vm_core.load(tmp_path / "moved.json")) == 5
