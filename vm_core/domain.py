"""The model's domain (SPEC 1.4 build tier and 1.5 plausible ranges): one
validation of a model's parameters, used when a model is built from the
databases, exported, and when a model file is loaded.

:data:`PLAUSIBLE` states a closed range per name.  Each range contains every
value of both shipped fiber-type databases (and of the shipped sample
muscles) with at least a factor of 10 around it on its side of zero, and is
chosen so that every model that builds gives finite, non-negative forces for
every input of SPEC 1.5 (``tests/core/test_domain.py`` draws parameters from
the whole of each range).  The README prints this table
(:func:`range_table_markdown`).
"""
from __future__ import annotations

import math
from typing import Mapping

from .errors import ValidationError

#: name -> (low, high, unit, what).  Time constants in ms, as stored.
PLAUSIBLE: dict[str, tuple[float, float, str, str]] = {
    # fiber type
    "f05": (0.5, 400.0, "pps", "f0.5"),
    "fmin": (0.0, 5.0, "f0.5", "Fmin"),
    "fmax": (0.2, 20.0, "f0.5", "Fmax"),
    "FL_omega": (0.07, 13.0, "", "force-length width"),
    "FL_beta": (0.15, 25.0, "", "force-length skewness"),
    "FL_rho": (0.15, 25.0, "", "force-length roundness"),
    "Vmax": (-150.0, -0.35, "L0/s", "maximal shortening velocity"),
    "cV0": (-60.0, 60.0, "", "force-velocity, concentric"),
    "cV1": (0.0, 95.0, "", "force-velocity, concentric length term"),
    "aV0": (-50.0, 0.0, "", "force-velocity, eccentric"),
    "aV1": (0.0, 85.0, "", "force-velocity, eccentric length term"),
    "aV2": (-55.0, 0.0, "", "force-velocity, eccentric length^2 term"),
    "bV": (0.017, 11.0, "L0/s", "force-velocity, eccentric curvature"),
    "af": (0.05, 6.0, "", "activation-frequency scale"),
    "nf0": (0.2, 22.0, "", "activation-frequency exponent"),
    "nf1": (0.0, 50.0, "", "activation-frequency length dependence"),
    "TL": (0.008, 1.0, "ms", "effective-length delay"),
    "Tf1": (1.2, 700.0, "ms", "rise time, length term"),
    "Tf2": (0.0, 500.0, "ms", "rise time, frequency term"),
    "Tf3": (1.6, 1000.0, "ms", "fall time"),
    "Tf4": (0.0, 510.0, "ms", "fall time, activation term"),
    "aS1": (0.1, 18.0, "", "sag level at low firing"),
    "aS2": (0.09, 10.0, "", "sag level at high firing"),
    "TS": (0.1, 450.0, "ms", "sag time constant"),
    "cY": (0.0, 3.5, "", "yield amount"),
    "VY": (0.01, 10.0, "L0/s", "yield velocity"),
    "TY": (0.1, 2000.0, "ms", "yield time constant"),
    # general parameters
    "specific_tension": (3.0, 320.0, "N/cm^2", "specific tension"),
    "viscosity": (0.0, 0.1, "F0 s/L0", "viscosity"),
    "c1": (2.3, 230.0, "", "PE1 scale"),
    "k1": (0.0046, 0.46, "", "PE1 curvature"),
    "Lr1": (0.11, 12.0, "Lmax", "PE1 rest length"),
    "c2": (-0.2, 0.0, "", "PE2 scale"),
    "k2": (-220.0, -1.8, "", "PE2 curvature"),
    "Lr2": (0.07, 7.9, "L0", "PE2 rest length"),
    "cT": (2.78, 278.0, "", "tendon scale"),
    "kT": (0.00047, 0.047, "", "tendon curvature"),
    "LrT": (0.0964, 9.64, "L0T", "tendon rest length"),
    # muscle (mass and L0T also cover SPEC 1.5's accuracy envelope)
    "mass": (0.1, 3000.0, "g", "mass"),
    "L0": (0.44, 150.0, "cm", "optimal fascicle length"),
    "L0T": (0.005, 350.0, "cm", "tendon length"),
    "Lpath": (1.5, 410.0, "cm", "maximal path length"),
    "Ur": (0.075, 0.999, "", "activation recruiting the last unit (Ur < 1 at entry)"),
    # derived geometry
    "L0T/L0": (0.005, 64.0, "", "tendon to fascicle length ratio"),
    "Lmax": (0.1, 15.0, "L0", "maximal fascicle length (derived; 0.5..1.8 is plausible)"),
}

FIBER_RANGE_NAMES = ("f05", "fmin", "fmax", "FL_omega", "FL_beta", "FL_rho", "Vmax", "cV0", "cV1", "aV0",
                     "aV1", "aV2", "bV", "af", "nf0", "nf1", "TL", "Tf1", "Tf2", "Tf3", "Tf4", "aS1", "aS2",
                     "TS", "cY", "VY", "TY")
GENERAL_RANGE_NAMES = ("specific_tension", "viscosity", "c1", "k1", "Lr1", "c2", "k2", "Lr2", "cT", "kT", "LrT")
MUSCLE_RANGE_NAMES = ("mass", "L0", "L0T", "Lpath", "Ur")
_LABELS = {"f05": "f0.5", "fmin": "Fmin", "fmax": "Fmax"}


def _finite(owner: str, name: str, value) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError, OverflowError):
        raise ValidationError(owner, _LABELS.get(name, name), value, "must be a number") from None
    if not math.isfinite(x):
        raise ValidationError(owner, _LABELS.get(name, name), value, "must be a finite number")
    return x


def check_range(owner: str, name: str, value) -> float:
    """Refuse *value* outside the plausible range of *name*."""
    x = _finite(owner, name, value)
    lo, hi, unit, _what = PLAUSIBLE[name]
    if not lo <= x <= hi:
        u = f" {unit}" if unit else ""
        raise ValidationError(owner, _LABELS.get(name, name), value,
                              f"outside the plausible range {lo:g} to {hi:g}{u} of a model")
    return x


def check_fiber_type(owner: str, t: Mapping) -> None:
    """The build tier of SPEC 1.4 and the plausible ranges of one fiber type
    (*t* maps attribute names to values: FL_omega ... TY, f05, fmin, fmax)."""
    v = {k: _finite(owner, k, t[k]) for k in FIBER_RANGE_NAMES}
    rules = [
        ("FL_omega", v["FL_omega"] > 0, "must be > 0"),
        ("FL_beta", v["FL_beta"] > 0, "must be > 0"),
        ("FL_rho", v["FL_rho"] > 0, "must be > 0"),
        ("Vmax", v["Vmax"] < 0, "must be < 0 (a shortening velocity)"),
        ("bV", v["bV"] > 0, "must be > 0"),
        ("af", v["af"] > 0, "must be > 0"),
        ("nf0", v["nf0"] > 0, "must be > 0"),
        ("f05", v["f05"] > 0, "must be > 0"),
        ("fmin", 0 <= v["fmin"] < v["fmax"], "must satisfy 0 <= Fmin < Fmax"),
        ("Tf1", v["Tf1"] > 0, "must be > 0 (a resting unit sits on the rise branch)"),
        ("Tf2", v["Tf2"] >= 0, "must be >= 0"),
        ("Tf3", v["Tf3"] > 0, "must be > 0"),
        ("Tf4", v["Tf4"] >= 0, "must be >= 0"),
        ("TL", v["TL"] > 0, "must be > 0"),
    ]
    has_sag = v["aS1"] != v["aS2"]
    has_yield = v["cY"] != 0
    if has_sag:
        rules.append(("TS", v["TS"] > 0, "must be > 0 when the type has sag (aS1 != aS2)"))
    if has_yield:
        rules.append(("VY", v["VY"] > 0, "must be > 0 when the type has yield (cY != 0)"))
        rules.append(("TY", v["TY"] > 0, "must be > 0 when the type has yield (cY != 0)"))
    for name, ok, rule in rules:
        if not ok:
            raise ValidationError(owner, _LABELS.get(name, name), v[name], rule)
    for name in FIBER_RANGE_NAMES:
        if name == "TS" and not has_sag or name in ("VY", "TY") and not has_yield:
            continue        # placeholders when the type has no sag / no yield
        check_range(owner, name, v[name])


def check_general(general: Mapping, owner: str = "general parameters") -> None:
    """Entry tier and plausible ranges of the general parameters."""
    for name in GENERAL_RANGE_NAMES:
        check_range(owner, name, general[name])


def check_muscle(owner: str, muscle: Mapping, lmax: float) -> None:
    """Plausible ranges of a muscle's morphometry (mass, L0, L0T, Lpath, Ur),
    of L0T/L0 and of its derived *lmax* (L0); Lmax <= 0 or non-finite is
    refused first with its own message (the path cannot hold the tendon)."""
    for name in MUSCLE_RANGE_NAMES:
        check_range(owner, name, muscle[name])
    check_range(owner, "L0T/L0", float(muscle["L0T"]) / float(muscle["L0"]))
    if not (math.isfinite(lmax) and lmax > 0):
        raise ValidationError(owner, "Lmax", lmax, "must be finite and > 0 L0: the path Lpath cannot "
                              "hold the tendon (check L0, L0T and Lpath)")
    check_range(owner, "Lmax", lmax)


def range_table_markdown() -> str:
    """The plausible ranges as a Markdown table (the README's)."""
    rows = ["| name | low | high | unit | meaning |", "|---|---|---|---|---|"]
    for name, (lo, hi, unit, what) in PLAUSIBLE.items():
        rows.append(f"| {_LABELS.get(name, name)} | {lo:g} | {hi:g} | {unit} | {what} |")
    return "\n".join(rows)
