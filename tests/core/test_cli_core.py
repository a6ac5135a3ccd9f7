"""`virtual-muscle convert` and `info`."""
import shutil
import subprocess
import sys

import pytest

import vm_core
from vm_core import shipped
from vm_core.cli import main


def test_convert_fiber_types_mat_json_mat(reference_dir, tmp_path, capsys):
    assert main(["convert", str(reference_dir / "feline_fiber_types.mat"), str(tmp_path / "f.json")]) == 0
    assert main(["convert", str(tmp_path / "f.json"), str(tmp_path / "f.mat")]) == 0
    assert vm_core.load(tmp_path / "f.mat") == vm_core.load(reference_dir / "feline_fiber_types.mat")
    assert "converted fiber-type database" in capsys.readouterr().out


def test_convert_muscles(reference_dir, tmp_path):
    shutil.copy(reference_dir / "human_fiber_types.mat", tmp_path)
    shutil.copy(reference_dir / "sample_muscles_original_layout.mat", tmp_path / "m.mat")
    assert main(["convert", str(tmp_path / "m.mat"), str(tmp_path / "m.json")]) == 0
    a, b = vm_core.load(tmp_path / "m.mat"), vm_core.load(tmp_path / "m.json")
    assert a == b


def test_info_lists_derived_values(capsys):
    assert main(["info", shipped.path(shipped.SAMPLE_MUSCLES)]) == 0
    out = capsys.readouterr().out
    assert "Brachialis" in out and "466.7" in out and "1.304" in out and "0.5/2" in out


def test_info_fiber_types(reference_dir, capsys):
    assert main(["info", str(reference_dir / "human_fiber_types.mat")]) == 0
    out = capsys.readouterr().out
    assert "2.7 um" in out and "SS" in out and "-1.67" in out


@pytest.mark.parametrize("content,needle", [(b"", "empty"), (b'{"x": 1}', "unknown kind"), (b"\x00\x01junk", "not a")])
def test_errors_are_one_line_and_nonzero(tmp_path, capsys, content, needle):
    p = tmp_path / "bad.json"
    p.write_bytes(content)
    assert main(["info", str(p)]) == 1
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and needle in err and str(p) in err


def test_missing_fiber_types_names_what_it_looked_for(reference_dir, tmp_path, capsys):
    shutil.copy(reference_dir / "sample_muscles_original_layout.mat", tmp_path / "m.mat")
    assert main(["info", str(tmp_path / "m.mat")]) == 1
    assert "human_fiber_types.mat" in capsys.readouterr().err
    assert main(["info", str(tmp_path / "m.mat"), "--fiber-types", str(reference_dir / "human_fiber_types.mat")]) == 0


def test_console_script_runs(tmp_path):
    r = subprocess.run([sys.executable, "-m", "vm_core.cli", "info", shipped.path(shipped.FELINE)],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and "feline" in r.stdout
