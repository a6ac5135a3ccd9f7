"""`virtual-muscle simulate`, `export` and `plot`."""
import csv
import shutil
import subprocess
import sys

import numpy as np
import pytest

import vm_core
from vm_core import shipped
from vm_core.cli import main

SAMPLE = shipped.path(shipped.SAMPLE_MUSCLES)


def _write_input(path, n=400, freq=True, length=0.1413):
    t = np.arange(n) * 1e-3
    u = np.clip((t - 0.05) / 0.1, 0, 1)
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["time", "length", "activation"] + (["frequency"] if freq else []))
        for k in range(n):
            w.writerow([t[k], length, u[k]] + ([30] if freq else []))
    return t, u


def _read(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    return rows[0], np.array(rows[1:], dtype=float)


def test_simulate_writes_one_row_per_input_time(tmp_path):
    t, u = _write_input(tmp_path / "in.csv")
    assert main(["simulate", SAMPLE, "--muscle", "Brachialis", "--input", str(tmp_path / "in.csv"),
                 "--output", str(tmp_path / "out.csv")]) == 0
    header, data = _read(tmp_path / "out.csv")
    assert header == ["time", "force", "activation", "force_f0", "fascicle_length", "fascicle_velocity"]
    assert data.shape == (len(t), 6)
    np.testing.assert_array_equal(data[:, 0], t)
    model = vm_core.build_model(shipped.open_untitled(shipped.SAMPLE_MUSCLES), "Brachialis")
    r = model.simulate(t, np.full_like(t, 0.1413), u)
    np.testing.assert_allclose(data[:, 1], r.force, rtol=0, atol=1e-9)
    assert data[:, 3] == pytest.approx(data[:, 1] / model.f0)


def test_simulate_recruitment_override_and_model_file(tmp_path):
    _write_input(tmp_path / "in.csv")
    assert main(["export", SAMPLE, "--muscle", "Soleus", "--muscle", "Brachialis", "-o", str(tmp_path / "m.json"),
                 "--recruitment", "intramuscular-fes"]) == 0
    assert main(["simulate", str(tmp_path / "m.json"), "--muscle", "Brachialis", "--input", str(tmp_path / "in.csv"),
                 "--output", str(tmp_path / "a.csv")]) == 0
    assert main(["simulate", SAMPLE, "--muscle", "Brachialis", "--recruitment", "intramuscular-fes",
                 "--input", str(tmp_path / "in.csv"), "--output", str(tmp_path / "b.csv")]) == 0
    np.testing.assert_allclose(_read(tmp_path / "a.csv")[1], _read(tmp_path / "b.csv")[1], atol=1e-9)


@pytest.mark.parametrize("case,needle", [
    ("unknown-muscle", "no muscle 'Nobody'"),
    ("bad-header", "bad CSV header"),
    ("not-increasing", "strictly increasing"),
    ("fes-no-frequency", "frequency"),
    ("wrong-kind", "fiber-type database"),
    ("ft-missing", "human_fiber_types"),
    ("not-a-number", "not a number"),
])
def test_simulate_errors_one_line_nonzero(tmp_path, capsys, reference_dir, case, needle):
    inp = tmp_path / "in.csv"
    _write_input(inp, n=20, freq=case != "fes-no-frequency")
    db, muscle, extra = SAMPLE, "Brachialis", []
    if case == "unknown-muscle":
        muscle = "Nobody"
    elif case == "bad-header":
        inp.write_text("t,len,act\n0,0.14,0\n")
    elif case == "not-increasing":
        inp.write_text("time,length,activation\n0,0.14,0\n0.002,0.14,0\n0.001,0.14,0\n")
    elif case == "fes-no-frequency":
        extra = ["--recruitment", "intramuscular-fes"]
    elif case == "wrong-kind":
        db = shipped.path(shipped.HUMAN)
    elif case == "ft-missing":
        shutil.copy(reference_dir / "sample_muscles_original_layout.mat", tmp_path / "m.mat")
        db = str(tmp_path / "m.mat")
    elif case == "not-a-number":
        inp.write_text("time,length,activation\n0,0.14,zero\n")
    rc = main(["simulate", db, "--muscle", muscle, "--input", str(inp), "--output", str(tmp_path / "o.csv")] + extra)
    err = capsys.readouterr().err.strip()
    assert rc == 1 and needle in err and err.count("\n") == 0, err
    assert not (tmp_path / "o.csv").exists()


def test_export_unknown_muscle(tmp_path, capsys):
    assert main(["export", SAMPLE, "--muscle", "Nobody", "-o", str(tmp_path / "m.json")]) == 1
    assert "Nobody" in capsys.readouterr().err


@pytest.mark.parametrize("ext", ["png", "svg", "csv"])
def test_plot_writes_picture_or_data(tmp_path, ext):
    out = tmp_path / f"p.{ext}"
    assert main(["plot", SAMPLE, "--muscle", "Brachialis", "--protocol", "tetanus", "-o", str(out)]) == 0
    data = out.read_bytes()
    if ext == "png":
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000
    elif ext == "svg":
        assert b"<svg" in data
    else:
        header, rows = _read(out)
        assert "force" in header and rows.shape[0] > 100


def test_plot_sweep_csv_and_option_checks(tmp_path, capsys):
    out = tmp_path / "fl.csv"
    assert main(["plot", SAMPLE, "--muscle", "Soleus", "--protocol", "force-length", "-o", str(out)]) == 0
    header, rows = _read(out)
    assert header == ["fascicle length (L0)", "force (F0)", "passive force (F0)"]
    assert "100%" in capsys.readouterr().err  # progress bar
    assert main(["plot", SAMPLE, "--muscle", "Soleus", "--protocol", "twitch", "--velocity", "2",
                 "-o", str(out)]) == 1
    assert main(["plot", SAMPLE, "--muscle", "Soleus", "--protocol", "wobble", "-o", str(out)]) == 1


def test_simulate_needs_no_qt(tmp_path):
    _write_input(tmp_path / "in.csv", n=50)
    code = ("import sys, importlib.abc\n"
            "class B(importlib.abc.MetaPathFinder):\n"
            "    def find_spec(self, n, p=None, t=None):\n"
            "        if n.split('.')[0] in ('PySide6', 'pyqtgraph'): raise ImportError(n)\n"
            "sys.meta_path.insert(0, B())\n"
            "from vm_core.cli import main\n"
            f"sys.exit(main(['simulate', {SAMPLE!r}, '--muscle', 'Brachialis', '--input', {str(tmp_path / 'in.csv')!r},"
            f" '--output', {str(tmp_path / 'o.csv')!r}]))\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
