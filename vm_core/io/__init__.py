"""Reading and writing databases: native JSON and the original .mat layout.

:func:`load` tells the kinds apart by content.  Every unreadable file raises
:class:`~vm_core.errors.FileFormatError` naming the file and the problem.
"""
from __future__ import annotations

import json
import math
import os
import stat
import zlib
from dataclasses import dataclass
from pathlib import Path

from ..errors import FiberTypeFileNotFound, FileFormatError, ValidationError, VMError
from ..fibertypes import FiberTypeDatabase
from ..limits import MAX_FILE_BYTES
from ..muscles import MuscleDatabase
from . import jsonfmt, matfmt
from .atomic import atomic_path, atomic_write_text

__all__ = ["load", "load_fiber_types", "load_muscles", "save_fiber_types", "save_muscles",
           "find_fiber_type_file", "detect_kind", "atomic_path", "atomic_write_text", "read_file_bytes",
           "format_version", "MatCompanion", "mat_fiber_type_plan", "FiberTypeCopyConflict",
           "check_finite_for_save"]

MAT_MAGIC = b"MATLAB 5.0 MAT-file"


class FiberTypeCopyConflict(VMError, FileExistsError):
    """Saving muscles as .mat would replace a different fiber-type file (SPEC 6)."""

    def __init__(self, path):
        self.path = str(path)
        super().__init__(f"{self.path}: a different fiber-type database already has the name the .mat muscle "
                         "database needs for its copy; not replaced (save elsewhere, or rename that file)")


def read_file_bytes(path, what: str = "database file") -> bytes:
    """The bytes of *path*, refusing what is not a regular file (a FIFO, a
    device such as /dev/zero, a folder) and files over the size limit, before
    reading anything."""
    p = Path(path)
    try:
        st = os.stat(p)
    except FileNotFoundError:
        raise FileNotFoundError(f"{path}: no such file") from None
    if stat.S_ISDIR(st.st_mode):
        raise FileFormatError(path, f"is a folder, not a {what}")
    if not stat.S_ISREG(st.st_mode):
        raise FileFormatError(path, f"is not a regular file (a device, pipe or socket), not a {what}")
    if st.st_size > MAX_FILE_BYTES:
        raise FileFormatError(path, f"is {st.st_size / 1e6:.0f} MB; files over {MAX_FILE_BYTES / 1e6:.0f} MB "
                              "are refused")
    with open(p, "rb") as f:
        data = f.read(MAX_FILE_BYTES + 1)
    if len(data) > MAX_FILE_BYTES:
        raise FileFormatError(path, f"is over {MAX_FILE_BYTES / 1e6:.0f} MB; refused")
    return data


def parse_json_bytes(data: bytes, path, what: str = "JSON"):
    """json.loads with one-line errors (deep nesting included)."""
    try:
        return json.loads(data.decode("utf-8-sig"))
    except UnicodeDecodeError:
        raise FileFormatError(path, f"not UTF-8 text ({what})") from None
    except json.JSONDecodeError as e:
        raise FileFormatError(path, f"corrupt or truncated JSON (line {e.lineno}, column {e.colno}: {e.msg})") \
            from None
    except RecursionError:
        raise FileFormatError(path, "JSON nested too deeply (not a Virtual Muscle file)") from None
    except (ValueError, OverflowError) as e:   # e.g. an integer with too many digits
        raise FileFormatError(path, f"unreadable JSON ({e})") from None


def format_version(v, path, newest: int, what: str = "format"):
    """The file's format version as an int; a number string ("1") reads as
    that number (SPEC 6).  Newer than *newest* is refused."""
    if isinstance(v, str) and v.strip().isdigit():
        v = int(v.strip())
    if isinstance(v, float) and v.is_integer():
        v = int(v)
    if isinstance(v, bool) or not isinstance(v, int):
        raise FileFormatError(path, f"{what} version {v!r} is not a version number")
    if v > newest:
        raise FileFormatError(path, f"written by a newer version of Virtual Muscle ({what} version {v})")
    return v


def _read_raw(path):
    """Return ('mat', dict) or ('json', dict) for *path*."""
    data = read_file_bytes(path)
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
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError:
        pass
    if text is not None and text.lstrip().startswith("{"):
        obj = parse_json_bytes(data, path)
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
    if kind != "model":
        obj["version"] = format_version(obj.get("version", 1), path, jsonfmt.VERSION)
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
        return _fiber_types_from(fmt, obj, path)
    try:
        if fmt == "mat":
            mdb, stored_ft, stored_derived = matfmt.read_muscles(obj, path)
        else:
            mdb, stored_ft = jsonfmt.muscles_from_json(obj, path)
            stored_derived = None
    except ValidationError as e:
        raise FileFormatError(path, str(e)) from None
    if isinstance(fiber_types, FiberTypeDatabase):
        ftdb = fiber_types
    else:
        ft_path = fiber_types if fiber_types is not None else find_fiber_type_file(path, stored_ft)
        ftdb = _load_fiber_types_only(ft_path, named_by=None if fiber_types is not None else path)
    mdb.fiber_type_db = ftdb
    if fiber_types is not None and ftdb.path:
        mdb.fiber_type_path = str(ftdb.path)
    report = [f"fiber types: {r}" for r in ftdb.load_report]
    for m in mdb.muscles:
        report += m.entry_problems()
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


def _fiber_types_from(fmt, obj, path) -> FiberTypeDatabase:
    try:
        db = matfmt.read_fiber_types(obj, path) if fmt == "mat" else jsonfmt.fiber_types_from_json(obj, path)
    except ValidationError as e:
        raise FileFormatError(path, str(e)) from None
    db.load_report = list(db.load_report) + db.entry_problems()
    return db


def _load_fiber_types_only(path, named_by=None) -> FiberTypeDatabase:
    """Read *path* as a fiber-type database without following anything it
    names (a muscle file naming itself, or two naming each other, ends here)."""
    fmt, obj = _read_raw(path)
    kind = _kind(fmt, obj, path)
    if kind != "fiber-types":
        what = {"muscles": "a muscle database", "model": "an exported model"}[kind]
        by = f" (named as the fiber-type database of {named_by})" if named_by is not None else ""
        raise FileFormatError(path, f"is {what}, not a fiber-type database{by}")
    return _fiber_types_from(fmt, obj, path)


def load_fiber_types(path) -> FiberTypeDatabase:
    """Load a fiber-type database; any other kind of file is refused."""
    return _load_fiber_types_only(path)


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


def _nonfinite(owner: str, field: str, value) -> None:
    try:
        ok = math.isfinite(value)
    except (TypeError, OverflowError):
        ok = False
    if not ok:
        raise ValidationError(owner, field, value, "cannot be saved: the value must be a finite number")


def check_finite_for_save(db) -> None:
    """Refuse to save a NaN or infinite value (SPEC 6), naming the fiber type
    or muscle and the field (both formats)."""
    from ..fibertypes import FIELD_LABELS, GENERAL_NUMERIC, NUMERIC_FIELDS
    ftdb = db if isinstance(db, FiberTypeDatabase) else None
    if isinstance(db, MuscleDatabase):
        for m in db.saved_muscles():
            for attr in ("mass", "L0", "L0T", "Lpath", "Ur"):
                _nonfinite(m.label, attr, getattr(m, attr))
            for ft, a in m.alloc.items():
                if not a.used:
                    continue
                _nonfinite(m.label, f"PCSA fraction of {ft}", a.fraction)
                for k, u in enumerate(a.units):
                    _nonfinite(m.label, f"unit {k + 1} of {ft}", u)
                if a.method == "geometric":
                    _nonfinite(m.label, f"fractional increase of {ft}", a.g)
        return
    for a in GENERAL_NUMERIC:
        _nonfinite("general parameters", a, getattr(ftdb.general, a))
    for ft in ftdb.saved_fiber_types():
        for a in NUMERIC_FIELDS:
            _nonfinite(ft.label, FIELD_LABELS.get(a, a), getattr(ft, a))


def save_fiber_types(db: FiberTypeDatabase, path) -> list[str]:
    """Atomic save of a fiber-type database; the format follows the extension.
    Returns the files written."""
    e = _ext(path)
    db.check_names()
    check_finite_for_save(db)
    if e == ".json":
        jsonfmt.save_json(jsonfmt.fiber_types_to_json(db), path)
    else:
        matfmt.write_fiber_types(db, path)
    return [str(path)]


@dataclass(frozen=True)
class MatCompanion:
    """What saving a muscle database as .mat does with its fiber types (SPEC 6).

    Attributes
    ----------
    stored : str
        The Fiber_Type_Database_File written into the muscle file.
    path : str
        The .mat fiber-type database it names (absolute).
    write : bool
        True when a .mat copy of the fiber-type database is written there.
    conflict : bool
        True when a *different* file already has that name (the GUI asks
        before replacing it; the command line refuses).
    """

    stored: str
    path: str
    write: bool
    conflict: bool


def _same_fiber_types(path, ftdb: FiberTypeDatabase) -> bool:
    try:
        other = load_fiber_types(path)
    except (VMError, OSError, ValueError):
        return False
    return other == ftdb and other.general.comments == ftdb.general.comments


def mat_fiber_type_plan(mdb: MuscleDatabase, path) -> MatCompanion:
    """Plan of :func:`save_muscles` for a .mat target *path*: a .mat muscle
    database names a .mat fiber-type database (the original reads nothing
    else).  When the fiber types come from a .mat file it is named as it is
    (relative where possible); otherwise (.json, shipped or untitled) a .mat
    copy is written beside the muscle file under the fiber-type file's base
    name and that base name is stored."""
    from .. import shipped
    ft_path = mdb.fiber_type_db.path or ""
    if ft_path and Path(ft_path).suffix.lower() == ".mat" and not shipped.is_shipped(ft_path):
        stored = jsonfmt._relative_ft_path(mdb, path)
        return MatCompanion(stored, os.path.abspath(ft_path), False, False)
    stem = Path(ft_path or mdb.fiber_type_path or "fiber_types").stem or "fiber_types"
    name = stem + ".mat"
    target = os.path.join(os.path.dirname(os.path.abspath(path)), name)
    if os.path.lexists(target):
        if _same_fiber_types(target, mdb.fiber_type_db):
            return MatCompanion(name, target, False, False)
        return MatCompanion(name, target, True, True)
    return MatCompanion(name, target, True, False)


def save_muscles(mdb: MuscleDatabase, path, replace_fiber_types: bool = False) -> list[str]:
    """Atomic save of a muscle database; the format follows the extension.

    A .mat save may also write a .mat copy of the fiber-type database
    (:func:`mat_fiber_type_plan`); a different file of that name is replaced
    only with *replace_fiber_types* (else :class:`FiberTypeCopyConflict`).

    Returns
    -------
    list of str
        The files written (the muscle file first), for the status line.
    """
    e = _ext(path)
    check_finite_for_save(mdb)
    if e == ".json":
        obj = jsonfmt.muscles_to_json(mdb, path)
        jsonfmt.save_json(obj, path)
        mdb.fiber_type_path = obj["fiber_type_database"]
        return [str(path)]
    plan = mat_fiber_type_plan(mdb, path)
    if plan.conflict and not replace_fiber_types:
        raise FiberTypeCopyConflict(plan.path)
    written = []
    if plan.write:
        save_fiber_types(mdb.fiber_type_db.copy(), plan.path)
        written.append(plan.path)
    matfmt.write_muscles(mdb, path, plan.stored)
    mdb.fiber_type_path = plan.stored
    return [str(path)] + written
