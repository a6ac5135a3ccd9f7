"""Reading and writing databases: native JSON and the original .mat layout.

:func:`load` tells the kinds apart by content.  Every unreadable file raises
:class:`~vm_core.errors.FileFormatError` naming the file and the problem.
"""
from __future__ import annotations

import json
import math
import os
import zlib
from pathlib import Path

from ..errors import FiberTypeFileNotFound, FileFormatError
from ..fibertypes import FiberTypeDatabase
from ..muscles import MuscleDatabase
from . import jsonfmt, matfmt
from .atomic import atomic_path, atomic_write_text

__all__ = ["load", "load_fiber_types", "load_muscles", "save_fiber_types", "save_muscles",
           "find_fiber_type_file", "detect_kind", "atomic_path", "atomic_write_text"]

MAT_MAGIC = b"MATLAB 5.0 MAT-file"


def _read_raw(path):
    """Return ('mat', dict) or ('json', dict) for *path*."""
    p = Path(path)
    if not p.exists():
        raise FileNotFoundError(f"{path}: no such file")
    if p.is_dir():
        raise FileFormatError(path, "is a folder, not a database file")
    data = p.read_bytes()
    if not data.strip():
        raise FileFormatError(path, "the file is empty")
    if data.startswith(MAT_MAGIC) or (len(data) >= 128 and data[126:128] in (b"IM", b"MI") and p.suffix == ".mat"):
        import io as _io
        import scipy.io as sio
        try:
            mat = sio.loadmat(_io.BytesIO(data))
        except (ValueError, TypeError, OSError, EOFError, IndexError, KeyError, zlib.error, MemoryError,
                UnicodeDecodeError, NotImplementedError) as e:
            raise FileFormatError(path, f"not a readable MATLAB .mat file (truncated or corrupt: {e})") from None
        except Exception as e:  # scipy raises assorted types on damaged files
            raise FileFormatError(path, f"not a readable MATLAB .mat file ({type(e).__name__}: {e})") from None
        return "mat", mat
    text = None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        pass
    if text is not None and text.lstrip().startswith("{"):
        try:
            obj = json.loads(text)
        except json.JSONDecodeError as e:
            raise FileFormatError(path, f"corrupt or truncated JSON (line {e.lineno}, column {e.colno}: {e.msg})") \
                from None
        if not isinstance(obj, dict):
            raise FileFormatError(path, "JSON of an unknown kind (not a Virtual Muscle file)")
        return "json", obj
    raise FileFormatError(path, "not a Virtual Muscle database (neither its JSON format nor a MATLAB .mat file)")


def detect_kind(path) -> str:
    """'fiber-types', 'muscles' or 'model' by content; FileFormatError otherwise."""
    fmt, obj = _read_raw(path)
    return _kind(fmt, obj, path)


def _kind(fmt, obj, path) -> str:
    if fmt == "mat":
        if "Fiber_Type_Database" in obj:
            return "fiber-types"
        if "Muscle_Morph" in obj and "Muscle_Model_Parameters" in obj:
            return "muscles"
        names = [k for k in obj if not k.startswith("__")]
        raise FileFormatError(path, f"a .mat file but not a Virtual Muscle database (variables: {names})")
    f = obj.get("format")
    if f == jsonfmt.FIBER_FORMAT:
        kind = "fiber-types"
    elif f == jsonfmt.MUSCLE_FORMAT:
        kind = "muscles"
    elif isinstance(f, str) and f.startswith(jsonfmt.MODEL_FORMAT):
        kind = "model"
    else:
        raise FileFormatError(path, "JSON of an unknown kind (no Virtual Muscle 'format' field)")
    v = obj.get("version", 1)
    if not isinstance(v, int) or v > jsonfmt.VERSION and kind != "model":
        raise FileFormatError(path, f"written by a newer version of Virtual Muscle (format version {v})")
    return kind


def load(path, fiber_types=None):
    """Load a fiber-type or muscle database (.json or original .mat).

    Parameters
    ----------
    path : str or Path
    fiber_types : str, Path or FiberTypeDatabase, optional
        For a muscle database: the fiber-type database to use instead of the
        stored one.

    Returns
    -------
    FiberTypeDatabase or MuscleDatabase
    """
    fmt, obj = _read_raw(path)
    kind = _kind(fmt, obj, path)
    if kind == "model":
        raise FileFormatError(path, "is an exported muscle model, not a database; open it with vm_core.load_model")
    if kind == "fiber-types":
        if fmt == "mat":
            return matfmt.read_fiber_types(obj, path)
        return jsonfmt.fiber_types_from_json(obj, path)
    if fmt == "mat":
        mdb, stored_ft, stored_derived = matfmt.read_muscles(obj, path)
    else:
        mdb, stored_ft = jsonfmt.muscles_from_json(obj, path)
        stored_derived = None
    if isinstance(fiber_types, FiberTypeDatabase):
        ftdb = fiber_types
    else:
        ft_path = fiber_types if fiber_types is not None else find_fiber_type_file(path, stored_ft)
        ftdb = load_fiber_types(ft_path)
    mdb.fiber_type_db = ftdb
    if fiber_types is not None and ftdb.path:
        mdb.fiber_type_path = str(ftdb.path)
    report = [f"fiber types: {r}" for r in ftdb.load_report]
    if stored_derived:
        for m, st in zip(mdb.muscles, stored_derived):
            d = mdb.derived(m)
            for key, val in (("Muscle_PCSA", d.pcsa), ("F0", d.f0), ("Lmax", d.lmax)):
                if key in st and not math.isclose(st[key], val, rel_tol=1e-6, abs_tol=1e-12):
                    report.append(f"{m.label}: stored {key} {st[key]:.8g} differs from the recomputed {val:.8g}")
    report += mdb.check_stored_units()
    mdb.load_report = report
    mdb.path = str(path)
    return mdb


def load_fiber_types(path) -> FiberTypeDatabase:
    db = load(path)
    if not isinstance(db, FiberTypeDatabase):
        raise FileFormatError(path, "is a muscle database, not a fiber-type database")
    return db


def load_muscles(path, fiber_types=None) -> MuscleDatabase:
    db = load(path, fiber_types=fiber_types)
    if not isinstance(db, MuscleDatabase):
        raise FileFormatError(path, "is a fiber-type database, not a muscle database")
    return db


def find_fiber_type_file(muscle_file, stored: str) -> str:
    """SPEC 2.3: the stored path (absolute or relative to the muscle file),
    then the stored base name beside the muscle file."""
    folder = os.path.dirname(os.path.abspath(muscle_file))
    tried = []
    if stored:
        s = stored.replace("\\", "/") if "\\" in stored and os.sep == "/" else stored
        cand = s if os.path.isabs(s) else os.path.join(folder, s)
        tried.append(cand)
        if os.path.isfile(cand):
            return cand
        beside = os.path.join(folder, os.path.basename(s))
        if beside not in tried:
            tried.append(beside)
            if os.path.isfile(beside):
                return beside
    else:
        tried.append("(no fiber-type database file is stored)")
    raise FiberTypeFileNotFound(muscle_file, tried)


def _ext(path) -> str:
    e = Path(path).suffix.lower()
    if e not in (".json", ".mat"):
        raise ValueError(f"{path}: save as .json or .mat")
    return e


def save_fiber_types(db: FiberTypeDatabase, path) -> None:
    """Atomic save of a fiber-type database; the format follows the extension."""
    e = _ext(path)
    db.check_names()
    if e == ".json":
        jsonfmt.save_json(jsonfmt.fiber_types_to_json(db), path)
    else:
        matfmt.write_fiber_types(db, path)


def save_muscles(mdb: MuscleDatabase, path) -> None:
    """Atomic save of a muscle database; the format follows the extension."""
    e = _ext(path)
    if e == ".json":
        obj = jsonfmt.muscles_to_json(mdb, path)
        jsonfmt.save_json(obj, path)
        mdb.fiber_type_path = obj["fiber_type_database"]
    else:
        ft_file = jsonfmt._relative_ft_path(mdb, path)
        matfmt.write_muscles(mdb, path, ft_file)
        mdb.fiber_type_path = ft_file
