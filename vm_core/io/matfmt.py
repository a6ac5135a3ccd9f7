"""The original MATLAB v5 .mat layouts (SPEC 6), read and written with scipy.io."""
from __future__ import annotations

import numpy as np
import scipy.io as sio

from ..apportion import format_method, parse_method
from ..errors import FileFormatError, ValidationError
from ..limits import MAX_FIBER_TYPES, MAX_MUSCLES, MAX_UNITS_PER_TYPE, check_unit_count, unit_count_rule
from ..fibertypes import (FIBER_FIELDS, GENERAL_FIELDS, FiberType, FiberTypeDatabase,
                          GeneralParameters, default_fiber_type)
from ..muscles import (OUTPUTS, OUTPUTS_FROM_ORIGINAL, RECRUITMENT, RECRUITMENT_FROM_ORIGINAL,
                       Allocation, Muscle, MuscleDatabase)
from .atomic import atomic_path

PE_FIELDS = ("c1", "k1", "Lr1", "c2", "k2", "Lr2")
MUSCLE_MORPH_FIELDS = ["Muscle_Name", "Mass", "L0T", "L0", "Muscle_PCSA", "F0", "Lpath", "Lmax", "Ur",
                       "Number_Units", "Fractional_PCSA", "Unit_PCSA", "Apportion_Method"]
MODEL_PARAM_FIELDS = ["Fiber_Type_Database_File", "Fiber_Type_Names", "Recruitment_Type",
                      "Additional_Outports", "Comments", "Version", "Default_Apportion_Method"]


# -- reading helpers ---------------------------------------------------------

def mat_string(x) -> str:
    """A char array as a Python string (SPEC 6: one row verbatim; several rows
    right-stripped and joined with newlines)."""
    if isinstance(x, str):
        return x
    a = np.asarray(x)
    if a.dtype == object:
        if a.size == 0:
            return ""
        return mat_string(a.ravel()[0])
    if a.size == 0:
        return ""
    if a.dtype.kind not in "US":
        raise TypeError(f"expected text, found {a.dtype}")
    rows = [str(r) for r in a.ravel()]
    if len(rows) == 1:
        return rows[0]
    return "\n".join(r.rstrip() for r in rows)


def mat_number(x) -> float:
    a = np.asarray(x)
    if a.dtype.kind not in "biuf" or a.size != 1:
        raise TypeError(f"expected a number, found {a.dtype} of shape {a.shape}")
    return float(a.ravel()[0])


def mat_vector(x) -> np.ndarray:
    a = np.asarray(x)
    if a.size == 0:
        return np.zeros(0)
    if a.dtype.kind not in "biuf":
        raise TypeError(f"expected numbers, found {a.dtype}")
    return a.astype(float)


def mat_cell_strings(x) -> list[str]:
    a = np.asarray(x)
    if a.dtype == object:
        return [mat_string(e) for e in a.ravel()]
    if a.size == 0:
        return []
    return [mat_string(a)]


def _struct_fields(s) -> list[str]:
    return list(s.dtype.names or [])


# -- writing helpers -----------------------------------------------------------

def string_to_mat(s: str):
    """A Python string as a char array: one row, or rows padded to the longest."""
    if "\n" not in s:
        return s
    rows = s.split("\n")
    width = max(max(len(r) for r in rows), 1)  # blank rows still need one column to exist
    return np.array([r.ljust(width) for r in rows], dtype=f"U{width}")


def cell_row(items) -> np.ndarray:
    c = np.empty((1, len(items)), dtype=object)
    for i, s in enumerate(items):
        c[0, i] = s
    return c


def _struct_array(field_names, records) -> np.ndarray:
    arr = np.empty((1, len(records)), dtype=[(f, object) for f in field_names])
    for i, rec in enumerate(records):
        for f in field_names:
            arr[0, i][f] = rec[f]
    return arr


def _savemat(path, variables: dict) -> None:
    with atomic_path(path) as tmp:
        sio.savemat(tmp, variables, appendmat=False, format="5", oned_as="row")


# -- fiber-type databases ------------------------------------------------------------

def read_fiber_types(mat: dict, path) -> FiberTypeDatabase:
    report: list[str] = []
    try:
        ftd = mat["Fiber_Type_Database"]
        gp = mat.get("FTD_General_Parameters")
        names = _struct_fields(ftd)
        if not names:
            raise FileFormatError(path, f"Fiber_Type_Database is a {np.asarray(ftd).dtype} array, not the "
                                  "struct array of fiber types")
        if gp is not None and not _struct_fields(gp):
            raise FileFormatError(path, f"FTD_General_Parameters is a {np.asarray(gp).dtype} array, not a struct")
        if np.asarray(ftd).size > MAX_FIBER_TYPES:
            raise FileFormatError(path, f"{np.asarray(ftd).size} fiber types: at most {MAX_FIBER_TYPES} fiber "
                                  "types per database")
        fts = []
        for k, e in enumerate(np.asarray(ftd).ravel()):
            ft = default_fiber_type()
            for attr, orig, *_ in FIBER_FIELDS:
                if orig not in names:
                    report.append(f"fiber type {k + 1}: {orig} missing, set to {getattr(ft, attr)!r}")
                    continue
                v = e[orig]
                if attr in ("name", "comments"):
                    setattr(ft, attr, mat_string(v))
                else:
                    a = np.asarray(v)
                    if a.size == 0:
                        report.append(f"fiber type {k + 1}: {orig} empty, set to {getattr(ft, attr)!r}")
                    else:
                        setattr(ft, attr, mat_number(v))
            fts.append((ft, e))
        general = GeneralParameters()
        gnames = _struct_fields(gp) if gp is not None else []
        g0 = np.asarray(gp).ravel()[0] if gp is not None and np.asarray(gp).size else None
        for attr, orig, _u, _d, default in GENERAL_FIELDS:
            if g0 is not None and orig in gnames and np.asarray(g0[orig]).size:
                setattr(general, attr, mat_number(g0[orig]))
            elif attr in PE_FIELDS and fts and orig in names and np.asarray(fts[0][1][orig]).size:
                setattr(general, attr, mat_number(fts[0][1][orig]))
                report.append(f"general parameter {orig} taken from the first fiber type")
            else:
                report.append(f"general parameter {orig} missing, default {default!r} used")
        if g0 is not None and "Comments" in gnames:
            general.comments = mat_string(g0["Comments"])
        if g0 is not None and "Version" in gnames:
            general.version = mat_string(g0["Version"])
    except (TypeError, ValueError, IndexError, KeyError) as e:
        raise FileFormatError(path, f"damaged fiber-type database ({e})") from None
    except OverflowError as e:
        raise FileFormatError(path, f"damaged fiber-type database (a number out of range: {e})") from None
    db = FiberTypeDatabase([f for f, _e in fts], general, path=str(path))
    db.load_report = report
    return db


def write_fiber_types(db: FiberTypeDatabase, path) -> None:
    records = []
    for ft in db.saved_fiber_types():
        rec = {}
        for attr, orig, *_ in FIBER_FIELDS:
            v = getattr(ft, attr)
            rec[orig] = string_to_mat(v) if isinstance(v, str) else np.float64(v)
        records.append(rec)
    g = db.general
    gfields = [o for _a, o, *_ in GENERAL_FIELDS] + ["Comments"]
    grec = {o: np.float64(getattr(g, a)) for a, o, *_ in GENERAL_FIELDS}
    grec["Comments"] = string_to_mat(g.comments)
    if g.version is not None:
        gfields.append("Version")
        grec["Version"] = g.version
    _savemat(path, {
        "Fiber_Type_Database": _struct_array([o for _a, o, *_ in FIBER_FIELDS], records),
        "FTD_General_Parameters": _struct_array(gfields, [grec]),
    })


# -- muscle databases --------------------------------------------------------------

def read_muscles(mat: dict, path):
    """Return (MuscleDatabase without fiber types, stored fiber-type path,
    stored derived values per muscle)."""
    try:
        mm = mat["Muscle_Morph"]
        if not _struct_fields(mm) or not _struct_fields(mat["Muscle_Model_Parameters"]):
            raise FileFormatError(path, "Muscle_Morph and Muscle_Model_Parameters must be struct arrays")
        if np.asarray(mm).size > MAX_MUSCLES:
            raise FileFormatError(path, f"{np.asarray(mm).size} muscles: at most {MAX_MUSCLES} muscles "
                                  "per database")
        mp = np.asarray(mat["Muscle_Model_Parameters"]).ravel()[0]
        pnames = _struct_fields(mat["Muscle_Model_Parameters"])
        ft_file = mat_string(mp["Fiber_Type_Database_File"]) if "Fiber_Type_Database_File" in pnames else ""
        cols = mat_cell_strings(mp["Fiber_Type_Names"]) if "Fiber_Type_Names" in pnames else []
        if len(cols) > MAX_FIBER_TYPES:
            raise FileFormatError(path, f"{len(cols)} fiber types: at most {MAX_FIBER_TYPES}")
        mdb = MuscleDatabase()
        rt = mat_string(mp["Recruitment_Type"]) if "Recruitment_Type" in pnames else "Natural"
        if rt not in RECRUITMENT_FROM_ORIGINAL:
            raise ValueError(f"unknown Recruitment_Type {rt!r}")
        mdb.recruitment = RECRUITMENT_FROM_ORIGINAL[rt]
        outs = mat_cell_strings(mp["Additional_Outports"]) if "Additional_Outports" in pnames else []
        mdb.outputs = [OUTPUTS_FROM_ORIGINAL[o] for o in outs if o in OUTPUTS_FROM_ORIGINAL]
        mdb.comments = mat_string(mp["Comments"]) if "Comments" in pnames else ""
        mdb.version = mat_string(mp["Version"]) if "Version" in pnames else "4.0"
        if "Default_Apportion_Method" in pnames:
            dam = mat_cell_strings(mp["Default_Apportion_Method"])
            mdb.default_apportion_method = dam[0] if dam else "default"
        stored = []
        for e in np.asarray(mm).ravel():
            m = Muscle(mat_string(e["Muscle_Name"]), mat_number(e["Mass"]), mat_number(e["L0"]),
                       mat_number(e["L0T"]), mat_number(e["Lpath"]), mat_number(e["Ur"]))
            nu = mat_vector(e["Number_Units"]).ravel()
            fr = mat_vector(e["Fractional_PCSA"]).ravel()
            up = np.atleast_2d(mat_vector(e["Unit_PCSA"]))
            methods = mat_cell_strings(e["Apportion_Method"]) if "Apportion_Method" in e.dtype.names else []
            if up.shape[0] > MAX_UNITS_PER_TYPE:
                raise ValidationError(m.label, "Unit_PCSA", f"{up.shape[0]} rows", unit_count_rule())
            for j, name in enumerate(cols):
                n = check_unit_count(m.label, name, nu[j]) if j < len(nu) else 0
                p = float(fr[j]) if j < len(fr) else 0.0
                if n and (up.ndim != 2 or up.shape[0] < n or up.shape[1] <= j):
                    raise ValidationError(m.label, f"Unit_PCSA of {name}", f"shape {up.shape}",
                                          f"must hold Number_Units = {n} values in column {j + 1}")
                units = [float(x) for x in up[:n, j]] if n else []
                meth, g = parse_method(methods[j]) if j < len(methods) else ("default", 0.0)
                if p or n:  # a 0/0 column is the same as no allocation
                    m.alloc[name] = Allocation(p, n, units, meth, g)
            stored.append({k: mat_number(e[k]) for k in ("Muscle_PCSA", "F0", "Lmax")
                           if k in e.dtype.names and np.asarray(e[k]).size == 1})
            mdb.muscles.append(m)
    except ValidationError as e:
        raise FileFormatError(path, str(e)) from None
    except (TypeError, ValueError, IndexError, KeyError, OverflowError) as e:
        raise FileFormatError(path, f"damaged muscle database ({type(e).__name__}: {e})") from None
    mdb.path = str(path)
    mdb.fiber_type_path = ft_file
    return mdb, ft_file, stored


def write_muscles(mdb: MuscleDatabase, path, ft_file: str) -> None:
    cols = mdb.columns()
    muscles = mdb.saved_muscles()
    extra = [n for m in muscles for n, a in m.alloc.items() if n not in cols and a.used]
    cols = cols + list(dict.fromkeys(extra))
    records = []
    for m in muscles:
        d = mdb.derived(m)
        max_units = max([m.allocation(c).n_units for c in cols] + [0])  # per muscle, as the original
        unit = np.zeros((max_units, len(cols)))
        for j, c in enumerate(cols):
            a = m.allocation(c)
            unit[: len(a.units), j] = a.units
        records.append({
            "Muscle_Name": m.name, "Mass": np.float64(m.mass), "L0T": np.float64(m.L0T),
            "L0": np.float64(m.L0), "Muscle_PCSA": np.float64(d.pcsa), "F0": np.float64(d.f0),
            "Lpath": np.float64(m.Lpath), "Lmax": np.float64(d.lmax), "Ur": np.float64(m.Ur),
            "Number_Units": np.array([[float(m.allocation(c).n_units) for c in cols]]),
            "Fractional_PCSA": np.array([[float(m.allocation(c).fraction) for c in cols]]),
            "Unit_PCSA": unit,
            "Apportion_Method": cell_row([m.allocation(c).method_string for c in cols]),
        })
    outs = [OUTPUTS[o] for o in mdb.outputs] or ["<none>"]
    params = {
        "Fiber_Type_Database_File": ft_file,
        "Fiber_Type_Names": cell_row(cols),
        "Recruitment_Type": RECRUITMENT[mdb.recruitment][1],
        "Additional_Outports": cell_row(outs),
        "Comments": string_to_mat(mdb.comments),
        "Version": mdb.version or "4.0",
        "Default_Apportion_Method": cell_row([mdb.default_apportion_method]),
    }
    _savemat(path, {"Muscle_Morph": _struct_array(MUSCLE_MORPH_FIELDS, records),
                    "Muscle_Model_Parameters": _struct_array(MODEL_PARAM_FIELDS, [params])})
