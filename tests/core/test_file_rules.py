"""Files as SPEC 6 says: modes kept, links written through, NaN refused
naming the field (JSON and .mat), numbers that overflow refused cleanly."""
import math
import os
import stat

import pytest

import vm_core
from vm_core import shipped
from vm_core.errors import FileFormatError, ValidationError


@pytest.fixture
def ftdb():
    return vm_core.load(shipped.path(shipped.FELINE))


@pytest.mark.parametrize("ext", [".json", ".mat"])
def test_replaced_file_keeps_its_mode_and_new_files_get_the_umask_default(ftdb, tmp_path, ext):
    p = tmp_path / f"f{ext}"
    old = os.umask(0o027)
    try:
        ftdb.save(p)
        assert stat.S_IMODE(os.stat(p).st_mode) == 0o640       # 0666 & ~umask, not 0600
        os.chmod(p, 0o604)
        ftdb.save(p)
        assert stat.S_IMODE(os.stat(p).st_mode) == 0o604
    finally:
        os.umask(old)


@pytest.mark.parametrize("ext", [".json", ".mat"])
def test_symbolic_link_is_written_through(ftdb, tmp_path, ext):
    target = tmp_path / "real" / f"f{ext}"
    target.parent.mkdir()
    ftdb.save(target)
    link = tmp_path / f"link{ext}"
    link.symlink_to(target)
    ftdb["F"].set("Tf1", 13.0)
    ftdb.save(link)
    assert link.is_symlink() and os.readlink(link) == str(target)
    assert vm_core.load(target)["F"].Tf1 == 13.0


@pytest.mark.parametrize("ext", [".json", ".mat"])
def test_nan_and_infinity_are_refused_naming_the_field(ftdb, tmp_path, ext):
    p = tmp_path / f"f{ext}"
    ftdb["F"].Tf1 = math.nan
    with pytest.raises(ValidationError, match="fiber type 'F': Tf1 = nan"):
        ftdb.save(p)
    assert not p.exists()
    mdb = vm_core.load(shipped.path(shipped.SAMPLE_MUSCLES))
    mdb.muscles[1].mass = math.inf
    with pytest.raises(ValidationError, match="Biceps long head.*mass = inf"):
        mdb.save(tmp_path / f"m{ext}")


def test_values_outside_the_entry_tier_are_kept_and_reported_on_load(ftdb, tmp_path):
    import json
    p = tmp_path / "f.json"
    ftdb.save(p)
    d = json.loads(p.read_text())
    d["general"]["k1"] = -1
    d["fiber_types"][0]["f05"] = 0
    p.write_text(json.dumps(d))
    db = vm_core.load(p)
    assert db.general.k1 == -1 and db["SS"].f05 == 0          # kept
    assert any("k1" in r for r in db.load_report) and any("f0.5" in r for r in db.load_report)
    mdb = vm_core.load(shipped.path(shipped.SAMPLE_MUSCLES), fiber_types=db)
    with pytest.raises(ValueError, match="k1 = -1"):           # refused when a model is built
        vm_core.build_model(mdb, "Brachialis")


def test_huge_integers_are_validation_errors_not_overflow(ftdb, tmp_path):
    with pytest.raises(ValidationError, match="finite"):
        ftdb["F"].set("Tf1", 10**400)
    p = tmp_path / "f.json"
    ftdb.save(p)
    p.write_text(p.read_text().replace('"Tf1": 12.1', '"Tf1": 1' + "0" * 400))
    with pytest.raises(FileFormatError, match="Tf1"):
        vm_core.load(p)
