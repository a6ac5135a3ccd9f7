"""Native JSON files: versioned, human-readable, stable key order, full precision."""
from __future__ import annotations

import json
import math
import os
from pathlib import Path

from ..errors import FileFormatError, ValidationError
from ..limits import MAX_FIBER_TYPES, MAX_MUSCLES
from ..fibertypes import FIBER_FIELDS, FiberType, FiberTypeDatabase, GeneralParameters
from ..muscles import Derived, Muscle, MuscleDatabase, RECRUITMENT, OUTPUTS
from .atomic import atomic_write_text

FIBER_FORMAT = "virtual-muscle/fiber-types"
MUSCLE_FORMAT = "virtual-muscle/muscles"
MODEL_FORMAT = "virtual-muscle/model"
VERSION = 1


def dumps(obj) -> str:
    return json.dumps(obj, indent=2, ensure_ascii=False, allow_nan=False) + "\n"


def fiber_types_to_json(db: FiberTypeDatabase) -> dict:
    g = db.general
    general = {a: getattr(g, a) for a in g.to_dict() if a not in ("comments", "version")}
    general["comments"] = g.comments
    if g.version is not None:
        general["version"] = g.version
    return {
        "format": FIBER_FORMAT,
        "version": VERSION,
        "general": general,
        "fiber_types": [{a: getattr(ft, a) for a, *_ in FIBER_FIELDS} for ft in db.saved_fiber_types()],
    }


def _list(d: dict, key: str, path, limit: int, what: str) -> list:
    v = d.get(key)
    if not isinstance(v, list):
        raise FileFormatError(path, f"'{key}' must be a list of {what}")
    if len(v) > limit:
        raise FileFormatError(path, f"{len(v)} {what}: at most {limit} {what} per database")
    return v


def fiber_types_from_json(d: dict, path) -> FiberTypeDatabase:
    items = _list(d, "fiber_types", path, MAX_FIBER_TYPES, "fiber types")
    try:
        fts = [FiberType.from_dict(x) for x in items]
        general = GeneralParameters.from_dict(d.get("general", {}))
    except ValidationError as e:
        raise FileFormatError(path, str(e)) from None
    except (KeyError, TypeError, ValueError, AttributeError) as e:
        raise FileFormatError(path, f"fiber-type database is damaged ({type(e).__name__}: {e})") from None
    return FiberTypeDatabase(fts, general, path=str(path))


def _relative_ft_path(mdb: MuscleDatabase, target) -> str:
    ft_path = mdb.fiber_type_db.path or mdb.fiber_type_path
    if not ft_path:
        return mdb.fiber_type_path or ""
    ft_abs = os.path.abspath(ft_path)
    folder = os.path.dirname(os.path.abspath(target))
    try:
        rel = os.path.relpath(ft_abs, folder)
    except ValueError:
        return ft_abs
    return ft_abs if rel.startswith("..") else rel


def muscles_to_json(mdb: MuscleDatabase, target) -> dict:
    cols = mdb.columns()
    muscles = []
    for m in mdb.saved_muscles():
        d = m.to_dict()
        order = cols + [n for n in m.alloc if n not in cols]
        d["fiber_types"] = {n: m.alloc[n].to_dict() for n in order if n in m.alloc and m.alloc[n].used}
        der = mdb.derived(m)
        d["derived"] = {k: (v if math.isfinite(v) else None)
                        for k, v in (("pcsa_cm2", der.pcsa), ("F0_N", der.f0), ("Lmax_L0", der.lmax))}
        muscles.append(d)
    return {
        "format": MUSCLE_FORMAT,
        "version": VERSION,
        "fiber_type_database": _relative_ft_path(mdb, target),
        "fiber_type_names": cols,
        "recruitment": mdb.recruitment,
        "outputs": list(mdb.outputs),
        "default_apportion_method": mdb.default_apportion_method,
        "comments": mdb.comments,
        "muscles": muscles,
    }


def muscles_from_json(d: dict, path):
    """Return (MuscleDatabase without fiber types, stored fiber-type path)."""
    items = _list(d, "muscles", path, MAX_MUSCLES, "muscles")
    try:
        mdb = MuscleDatabase(muscles=[Muscle.from_dict(x) for x in items])
        mdb.recruitment = d.get("recruitment", "natural-discrete")
        if mdb.recruitment not in RECRUITMENT:
            raise ValueError(f"unknown recruitment strategy {mdb.recruitment!r}")
        mdb.outputs = [o for o in d.get("outputs", []) if o in OUTPUTS]
        mdb.comments = str(d.get("comments", ""))
        mdb.default_apportion_method = d.get("default_apportion_method", "default")
        stored = str(d.get("fiber_type_database", ""))
    except ValidationError as e:
        raise FileFormatError(path, str(e)) from None
    except (KeyError, TypeError, ValueError, AttributeError) as e:
        raise FileFormatError(path, f"muscle database is damaged ({type(e).__name__}: {e})") from None
    mdb.fiber_type_path = stored
    mdb.path = str(path)
    return mdb, stored


def save_json(obj: dict, path) -> None:
    atomic_write_text(path, dumps(obj))
