"""Fiber types, general parameters and the fiber-type database (SPEC 1).

A :class:`FiberType` holds the coefficients of one fiber type under their
original names (``FL_omega``, ``Vmax``, ``Tf1`` ...).  Time constants are in
milliseconds, as stored in the original databases.  The rescaling rules of
SPEC 1.3 live here as methods; the validation rules of SPEC 1.4 as
:func:`check_entry` (at entry) and :meth:`FiberType.check_for_model` (at
model building).
"""
from __future__ import annotations

import copy
import math
import re
from dataclasses import dataclass, field, fields

from .errors import ValidationError
from .naming import NamedCollection

# ---------------------------------------------------------------------------
# Field tables
# ---------------------------------------------------------------------------

#: (attribute, original .mat name, unit, description) in the original file order.
FIBER_FIELDS: list[tuple[str, str, str, str]] = [
    ("name", "Fiber_Type_Name", "", "unique name of the fiber type"),
    ("recruitment_rank", "Recruitment_Rank", "", "lower ranks are recruited first"),
    ("f05", "F0_5", "pps", "firing rate giving half of tetanic force at L0"),
    ("fmax", "Fmax", "f0.5", "firing rate at full activation"),
    ("fmin", "Fmin", "f0.5", "firing rate at recruitment"),
    ("comments", "Comments", "", "free text"),
    ("FL_omega", "FL_omega", "", "force-length width"),
    ("FL_beta", "FL_beta", "", "force-length skewness"),
    ("FL_rho", "FL_rho", "", "force-length roundness"),
    ("Vmax", "Vmax", "L0/s", "maximal shortening velocity (negative)"),
    ("cV0", "cV0", "", "force-velocity, concentric"),
    ("cV1", "cV1", "", "force-velocity, concentric length term"),
    ("aV0", "aV0", "", "force-velocity, eccentric"),
    ("aV1", "aV1", "", "force-velocity, eccentric length term"),
    ("aV2", "aV2", "", "force-velocity, eccentric length^2 term"),
    ("bV", "bV", "L0/s", "force-velocity, eccentric curvature"),
    ("af", "af", "", "activation-frequency scale"),
    ("nf0", "nf0", "", "activation-frequency exponent"),
    ("nf1", "nf1", "", "activation-frequency length dependence"),
    ("TL", "TL", "ms", "effective-length delay (Brown & Cheng)"),
    ("Tf1", "Tf1", "ms", "rise time, length term"),
    ("Tf2", "Tf2", "ms", "rise time, frequency term"),
    ("Tf3", "Tf3", "ms", "fall time"),
    ("Tf4", "Tf4", "ms", "fall time, activation term"),
    ("aS1", "aS1", "", "sag level at low firing"),
    ("aS2", "aS2", "", "sag level at high firing"),
    ("TS", "TS", "ms", "sag time constant"),
    ("cY", "cY", "", "yield amount (0 = no yield)"),
    ("VY", "VY", "L0/s", "yield velocity"),
    ("TY", "TY", "ms", "yield time constant"),
    ("v05", "V0_5", "L0/s", "shortening velocity halving tetanic force (derived)"),
    ("ch0", "ch0", "", "energy rate constant (stored, unused)"),
    ("ch1", "ch1", "", "energy rate constant (stored, unused)"),
    ("ch2", "ch2", "", "energy rate constant (stored, unused)"),
    ("ch3", "ch3", "", "energy rate constant (stored, unused)"),
]

#: Attribute names of all numeric fields of a fiber type.
NUMERIC_FIELDS: list[str] = [a for a, *_ in FIBER_FIELDS if a not in ("name", "comments")]
#: Original name -> attribute, and back.
ORIGINAL_TO_ATTR = {orig: attr for attr, orig, *_ in FIBER_FIELDS}
ATTR_TO_ORIGINAL = {attr: orig for attr, orig, *_ in FIBER_FIELDS}
FIELD_UNITS = {attr: unit for attr, _o, unit, _d in FIBER_FIELDS}
FIELD_DESCRIPTIONS = {attr: d for attr, _o, _u, d in FIBER_FIELDS}
#: Label shown to users (the manual's names).
FIELD_LABELS = {a: a for a in ATTR_TO_ORIGINAL}
FIELD_LABELS.update({"name": "Name", "recruitment_rank": "Recruitment rank", "f05": "f0.5",
                     "fmax": "Fmax", "fmin": "Fmin", "v05": "V0.5", "comments": "Comments"})

#: Coefficients grouped by curve, for the coefficient editor.
COEFFICIENT_GROUPS: list[tuple[str, list[str]]] = [
    ("Force-length", ["FL_omega", "FL_beta", "FL_rho"]),
    ("Force-velocity", ["Vmax", "cV0", "cV1", "aV0", "aV1", "aV2", "bV"]),
    ("Activation-frequency", ["af", "nf0", "nf1"]),
    ("Effective length", ["TL"]),
    ("Rise and fall", ["Tf1", "Tf2", "Tf3", "Tf4"]),
    ("Sag", ["aS1", "aS2", "TS"]),
    ("Yield", ["cY", "VY", "TY"]),
    ("Energy constants", ["ch0", "ch1", "ch2", "ch3"]),
]

#: (attribute, original name, unit, description, default) of the general parameters.
GENERAL_FIELDS: list[tuple[str, str, str, str, float]] = [
    ("sarcomere_length", "Sarcomere_Length", "um", "optimal sarcomere length", 2.4),
    ("specific_tension", "Specific_Tension", "N/cm^2", "specific tension", 31.8),
    ("viscosity", "Viscosity", "F0 s/L0", "viscosity eta", 0.01),
    ("c1", "c1", "", "PE1 scale", 23.0),
    ("k1", "k1", "", "PE1 curvature", 0.046),
    ("Lr1", "Lr1", "Lmax", "PE1 rest length (of Lmax)", 1.17),
    ("c2", "c2", "", "PE2 scale", -0.02),
    ("k2", "k2", "", "PE2 curvature", -18.7),
    ("Lr2", "Lr2", "L0", "PE2 rest length", 0.79),
    ("cT", "cT", "", "tendon scale", 27.8),
    ("kT", "kT", "", "tendon curvature", 0.0047),
    ("LrT", "LrT", "L0T", "tendon rest length", 0.964),
]
GENERAL_NUMERIC = [a for a, *_ in GENERAL_FIELDS]
GENERAL_DEFAULTS = {a: d for a, _o, _u, _d, d in GENERAL_FIELDS}
GENERAL_ORIGINAL = {a: o for a, o, *_ in GENERAL_FIELDS}
GENERAL_UNITS = {a: u for a, _o, u, *_ in GENERAL_FIELDS}
GENERAL_DESCRIPTIONS = {a: d for a, _o, _u, d, _x in GENERAL_FIELDS}


def _general_label(attr: str, description: str) -> str:
    """'PE1 rest length (of Lmax)' of Lr1 -> 'PE1 rest length (Lr1)'; the
    parameters with a plain name keep it alone ('Specific tension')."""
    what = description.split(" (")[0]
    what = what[:1].upper() + what[1:]
    return what if attr in ("sarcomere_length", "specific_tension", "viscosity") else f"{what} ({attr})"


#: Label shown to users (the apps' rows and form fields, the undo list).
GENERAL_LABELS = {a: _general_label(a, d) for a, d in GENERAL_DESCRIPTIONS.items()}

TIME_CONSTANTS = ("Tf1", "Tf2", "Tf3", "Tf4")
F05_SCALES = ("time-constants", "time-constants-and-v05", "none")


_NUMBER_TEXT = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?|[+-]?(inf|infinity|nan)", re.IGNORECASE)


def parse_number(owner: str, field_: str, text: str) -> float:
    """A number typed or read as text: decimal notation only (Python's own
    float() also takes "1_5" as 15; that is refused here)."""
    s = str(text).strip()
    if not _NUMBER_TEXT.fullmatch(s):
        raise ValidationError(owner, field_, text, "must be a number")
    return float(s)


def _finite_number(owner: str, field_: str, value) -> float:
    """Convert *value* to a finite float or raise :class:`ValidationError`."""
    orig = value
    if isinstance(value, bool):
        raise ValidationError(owner, field_, value, "must be a number")
    if isinstance(value, str):
        value = parse_number(owner, field_, value)
    try:
        x = float(value)
    except OverflowError:
        raise ValidationError(owner, field_, orig, "must be a finite number") from None
    except (TypeError, ValueError):
        raise ValidationError(owner, field_, orig, "must be a number") from None
    if not math.isfinite(x):
        raise ValidationError(owner, field_, orig, "must be a finite number")
    return x


def stored_number(owner: str, field_: str, value) -> float:
    """A number read from a file, as a float: non-finite values are kept (and
    reported by the entry checks), anything that is not a number, or an
    integer too large for a float, is refused."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        import numpy as np
        if not isinstance(value, (np.integer, np.floating)):
            raise ValidationError(owner, field_, value, "must be a number")
    try:
        return float(value)
    except OverflowError:
        raise ValidationError(owner, field_, value, "must be a finite number") from None


# ---------------------------------------------------------------------------
# Fiber type
# ---------------------------------------------------------------------------

@dataclass
class FiberType:
    """One fiber type: coefficients under their original names.

    Time constants ``TL``, ``Tf1`` .. ``Tf4``, ``TS``, ``TY`` are in ms;
    ``f05`` in pulses per second; ``v05`` and ``Vmax`` in L0/s (negative).
    """

    name: str = ""
    recruitment_rank: float = 0.0
    f05: float = 0.0
    fmax: float = 2.0
    fmin: float = 0.5
    comments: str = ""
    FL_omega: float = 0.0
    FL_beta: float = 0.0
    FL_rho: float = 0.0
    Vmax: float = 0.0
    cV0: float = 0.0
    cV1: float = 0.0
    aV0: float = 0.0
    aV1: float = 0.0
    aV2: float = 0.0
    bV: float = 0.0
    af: float = 0.0
    nf0: float = 0.0
    nf1: float = 0.0
    TL: float = 0.0
    Tf1: float = 0.0
    Tf2: float = 0.0
    Tf3: float = 0.0
    Tf4: float = 0.0
    aS1: float = 0.0
    aS2: float = 0.0
    TS: float = 0.0
    cY: float = 0.0
    VY: float = 0.0
    TY: float = 0.0
    v05: float = 0.0
    ch0: float = 0.0
    ch1: float = 0.0
    ch2: float = 0.0
    ch3: float = 0.0

    def __repr__(self) -> str:
        return (f"FiberType({self.name!r}, rank={self.recruitment_rank:g}, f05={self.f05:g} pps, "
                f"V05={self.v05:.4g} L0/s, Vmax={self.Vmax:.4g}, Fmin={self.fmin:g}, Fmax={self.fmax:g})")

    # -- state ----------------------------------------------------------------
    def to_dict(self) -> dict:
        """All fields, in the original order, as plain Python values."""
        return {f.name: getattr(self, f.name) for f in fields(self)}

    @classmethod
    def from_dict(cls, d: dict) -> "FiberType":
        """From a dict of fields (a file's or a snapshot's); a field that is not
        a number raises :class:`ValidationError` naming it."""
        ft = cls()
        if not isinstance(d, dict):
            raise ValidationError("fiber type", "fields", type(d).__name__, "must be an object of named fields")
        if "name" in d:
            ft.name = str(d["name"])
        for f in fields(cls):
            if f.name in d and f.name != "name":
                v = d[f.name]
                setattr(ft, f.name, str(v) if f.name == "comments" else stored_number(ft.label, f.name, v))
        return ft

    def entry_problems(self) -> list[str]:
        """Values outside the entry tier (kept on load, reported)."""
        out = []
        for a in NUMERIC_FIELDS:
            v = getattr(self, a)
            if not math.isfinite(v):
                out.append(f"{self.label}: {FIELD_LABELS.get(a, a)} = {v!r} is not finite")
        if math.isfinite(self.f05) and not self.f05 > 0:
            out.append(f"{self.label}: f0.5 = {self.f05!r} should be > 0 pps")
        if not (0 <= self.fmin < self.fmax):
            out.append(f"{self.label}: Fmin = {self.fmin!r}, Fmax = {self.fmax!r} should satisfy 0 <= Fmin < Fmax")
        return out

    def copy(self) -> "FiberType":
        return copy.copy(self)

    @property
    def has_sag(self) -> bool:
        """Sag is encoded as aS1 != aS2."""
        return self.aS1 != self.aS2

    @property
    def has_yield(self) -> bool:
        """Yield is encoded as cY != 0."""
        return self.cY != 0

    def derived_v05(self) -> float:
        """V0.5 = Vmax / (cV0 + cV1 + 2) (SPEC 1.1), in L0/s."""
        den = self.cV0 + self.cV1 + 2.0
        return self.Vmax / den if den != 0 else 0.0

    @property
    def label(self) -> str:
        return f"fiber type {self.name!r}" if self.name else "unnamed fiber type"

    # -- entry-tier edits -----------------------------------------------------
    def set(self, attr: str, value) -> None:
        """Set one field with the entry rules of SPEC 1.4.

        ``v05`` and ``f05`` set this way do **not** rescale (use
        :meth:`set_v05` / :meth:`set_f05`).  Setting ``Vmax``, ``cV0`` or
        ``cV1`` recomputes ``v05``.
        """
        if attr == "name":
            self.name = "" if value is None else str(value).strip()   # spaces alone are no name
            return
        if attr == "comments":
            self.comments = "" if value is None else str(value)
            return
        x = check_entry(self, attr, value)
        setattr(self, attr, x)
        if attr in ("Vmax", "cV0", "cV1"):
            self.v05 = self.derived_v05()

    # -- rescaling rules (SPEC 1.3) ------------------------------------------
    def set_v05(self, value, scale_f05: bool = False) -> None:
        """Change V0.5 and rescale Vmax, bV, ch0, ch3 in proportion.

        Parameters
        ----------
        value : float
            New V0.5 in L0/s.  A positive entry is a shortening velocity and is
            negated; 0 is refused.
        scale_f05 : bool
            Also scale f0.5 by the same ratio and divide Tf1..Tf4 by it.
        """
        new = _finite_number(self.label, "V0.5", value)
        if new == 0:
            raise ValidationError(self.label, "V0.5", value, "must not be 0 (a shortening velocity, L0/s)")
        new = -abs(new)
        old = self.v05
        if old == 0:
            self.v05 = new
            return
        r = new / old
        trial = self.copy()
        trial._scale_velocity(r)
        if scale_f05:
            trial.f05 *= r
            trial._divide_time_constants(r)
        trial.v05 = new
        self._commit_rescale(trial, "V0.5", value)

    def _scale_velocity(self, r: float) -> None:
        self.Vmax *= r
        self.bV *= r
        self.ch0 *= r
        self.ch3 *= r

    def _divide_time_constants(self, r: float) -> None:
        for t in TIME_CONSTANTS:
            setattr(self, t, getattr(self, t) / r if r != 0 else math.inf)

    def _commit_rescale(self, trial: "FiberType", field_: str, value) -> None:
        """Adopt *trial*'s numbers unless the rescale produced non-finite or
        vanishing values (a ratio too extreme to apply)."""
        for a in NUMERIC_FIELDS:
            v = getattr(trial, a)
            if not math.isfinite(v) or (v == 0 and getattr(self, a) != 0 and a in ("f05", "v05")):
                raise ValidationError(self.label, field_, value,
                                      f"rescaling by that ratio makes {FIELD_LABELS.get(a, a)} non-finite")
        for a in NUMERIC_FIELDS:
            setattr(self, a, getattr(trial, a))

    def set_f05(self, value, scale: str = "time-constants") -> None:
        """Change f0.5 (pps) with one of the three outcomes of SPEC 1.3.

        Parameters
        ----------
        value : float
            New f0.5 in pps, > 0.
        scale : {"time-constants", "time-constants-and-v05", "none"}
            ``"time-constants"``: Tf1..Tf4 /= r; ``"time-constants-and-v05"``:
            also V0.5, Vmax, bV, ch0, ch3 *= r; ``"none"``: only f0.5 changes.
        """
        if scale not in F05_SCALES:
            raise ValueError(f"scale must be one of {F05_SCALES}, not {scale!r}")
        new = check_entry(self, "f05", value)
        old = self.f05
        trial = self.copy()
        if old != 0 and scale != "none":
            r = new / old
            trial._divide_time_constants(r)
            if scale == "time-constants-and-v05" and trial.v05 != 0:
                trial._scale_velocity(r)
                trial.v05 *= r
        trial.f05 = new
        self._commit_rescale(trial, "f0.5", value)

    def rescale_fl_for_sarcomere(self, sl_old: float, sl_new: float) -> None:
        """Rescale FL_omega for a new optimal sarcomere length (SPEC 1.3)."""
        self.FL_omega = rescaled_fl_omega(self.FL_omega, self.FL_beta, self.FL_rho, sl_old, sl_new)

    # -- build-tier validation -----------------------------------------------
    def check_for_model(self) -> None:
        """Raise :class:`ValidationError` unless a model can be built: the
        build tier of SPEC 1.4 and the plausible ranges of SPEC 1.5 (the rules
        are :func:`vm_core.domain.check_fiber_type`, one implementation)."""
        from .domain import check_fiber_type
        check_fiber_type(self.label, self.to_dict())


@dataclass(frozen=True)
class EditPlan:
    """What an entry of V0.5, f0.5 or the sarcomere length would do (SPEC 1.3):
    *value* is what would be stored (V0.5 entries are negated), *changed*
    whether that differs from the stored value (an unchanged entry is no
    edit), *ask* whether the rescaling question must be asked first."""

    value: float
    changed: bool
    ask: bool


def plan_edit(ft: "FiberType", attr: str, value) -> EditPlan:
    """The plan of an entry of ``v05`` or ``f05`` of *ft* (ValidationError when refused)."""
    if attr == "v05":
        x = check_entry(ft, "v05", value)
        new = -abs(x)                       # a shortening velocity: stored negative
        if new == 0:
            raise ValidationError(ft.label, "V0.5", value, "must not be 0 (a shortening velocity, L0/s)")
        return EditPlan(new, new != ft.v05, new != ft.v05 and ft.v05 != 0)
    if attr == "f05":
        new = check_entry(ft, "f05", value)
        return EditPlan(new, new != ft.f05, new != ft.f05 and ft.f05 != 0)
    raise KeyError(f"no rescaling rule for {attr!r}")


def plan_sarcomere_length(db: "FiberTypeDatabase", value) -> EditPlan:
    """The plan of a new optimal sarcomere length of *db* (asks whether to rescale FL and PE2)."""
    new = check_general_entry("sarcomere_length", value)
    old = db.general.sarcomere_length
    return EditPlan(new, new != old, new != old)


def check_entry(ft: FiberType, attr: str, value) -> float:
    """Entry-tier check of one numeric fiber-type field; returns the float.

    Raises
    ------
    ValidationError
        Naming the fiber type, the field, the value and the rule.
    """
    label = FIELD_LABELS.get(attr, attr)
    if attr not in NUMERIC_FIELDS:
        raise KeyError(f"unknown fiber-type field {attr!r}")
    x = _finite_number(ft.label, label, value)
    if attr == "f05" and not x > 0:
        raise ValidationError(ft.label, label, value, "must be > 0 pps")
    if attr == "fmin" and not (0 <= x < ft.fmax):
        raise ValidationError(ft.label, label, value, f"must satisfy 0 <= Fmin < Fmax (Fmax = {ft.fmax:g})")
    if attr == "fmax" and not (x > ft.fmin and x > 0):
        raise ValidationError(ft.label, label, value, f"must satisfy Fmax > Fmin (Fmin = {ft.fmin:g})")
    if attr == "v05" and x == 0:
        raise ValidationError(ft.label, label, value, "must not be 0")
    return x


# ---------------------------------------------------------------------------
# Sarcomere-length rescaling of FL (SPEC 1.3)
# ---------------------------------------------------------------------------

def _len_a(sl: float) -> float:
    thin = 0.5 * (sl - 0.1 - 0.17 / 2)
    return 2 * thin + 0.1 - (1 - 0.9) / 0.28


def _len_d(sl: float) -> float:
    thin = 0.5 * (sl - 0.1 - 0.17 / 2)
    return 2 * thin + 0.17 + 0.1 + (1 - 0.9) / 1.6


def rescaled_fl_omega(omega: float, beta: float, rho: float, sl_old: float, sl_new: float) -> float:
    """FL_omega for a new optimal sarcomere length, thick filament constant.

    Parameters
    ----------
    omega, beta, rho : float
        Force-length coefficients.
    sl_old, sl_new : float
        Old and new optimal sarcomere lengths, um.
    """
    if not (omega > 0 and beta > 0 and rho > 0) or sl_old == sl_new:
        return omega  # no FL curve to rescale (omega stays 0 when it was 0)
    try:
        t = (-math.log(0.9)) ** (1.0 / rho)
        L1 = (1 - omega * t) ** (1.0 / beta) if 1 - omega * t > 0 else 0.0
        L2 = (1 + omega * t) ** (1.0 / beta)
        dw_dL1 = -beta * L2 ** (beta - 1) / t
        dw_dL2 = beta * L1 ** (beta - 1) / t if L1 > 0 else 0.0
        dL1 = _len_a(sl_new) / sl_new - _len_a(sl_old) / sl_old
        dL2 = _len_d(sl_new) / sl_new - _len_d(sl_old) / sl_old
        return omega + 0.5 * (dw_dL1 * dL1 + dw_dL2 * dL2)
    except (ZeroDivisionError, OverflowError):
        return math.nan     # an FL curve too extreme to rescale (e.g. FL_rho 0.002): the caller refuses


# ---------------------------------------------------------------------------
# General parameters
# ---------------------------------------------------------------------------

@dataclass
class GeneralParameters:
    """Database-wide parameters: sarcomere length (um), specific tension
    (N/cm^2), viscosity, passive PE1/PE2 and tendon coefficients."""

    sarcomere_length: float = 2.4
    specific_tension: float = 31.8
    viscosity: float = 0.01
    c1: float = 23.0
    k1: float = 0.046
    Lr1: float = 1.17
    c2: float = -0.02
    k2: float = -18.7
    Lr2: float = 0.79
    cT: float = 27.8
    kT: float = 0.0047
    LrT: float = 0.964
    comments: str = ""
    version: str | None = None

    def __repr__(self) -> str:
        return (f"GeneralParameters(SL={self.sarcomere_length:g} um, ST={self.specific_tension:g} N/cm^2, "
                f"eta={self.viscosity:g}, PE1=({self.c1:g}, {self.k1:g}, {self.Lr1:g}), "
                f"PE2=({self.c2:g}, {self.k2:g}, {self.Lr2:g}), SE=({self.cT:g}, {self.kT:g}, {self.LrT:g}))")

    def to_dict(self) -> dict:
        return {f.name: getattr(self, f.name) for f in fields(self)}

    @classmethod
    def from_dict(cls, d: dict) -> "GeneralParameters":
        g = cls()
        if not isinstance(d, dict):
            raise ValidationError("general parameters", "fields", type(d).__name__,
                                  "must be an object of named fields")
        for a in GENERAL_NUMERIC:
            if a in d:
                setattr(g, a, stored_number("general parameters", a, d[a]))
        g.comments = str(d.get("comments", ""))
        g.version = d.get("version")
        return g

    def entry_problems(self) -> list[str]:
        """Values outside the entry tier (kept on load, reported)."""
        out = []
        for a in GENERAL_NUMERIC:
            try:
                check_general_entry(a, getattr(self, a))
            except ValidationError as e:
                out.append(f"general parameter {a} = {getattr(self, a)!r}: {e.rule}")
        return out

    def set(self, attr: str, value) -> None:
        """Set one parameter with the entry rules (sarcomere length does not
        rescale here: use :meth:`FiberTypeDatabase.set_sarcomere_length`)."""
        if attr == "comments":
            self.comments = str(value)
            return
        setattr(self, attr, check_general_entry(attr, value))


def check_general_entry(attr: str, value) -> float:
    """Entry rules of the general parameters (SPEC 1.4)."""
    if attr not in GENERAL_NUMERIC:
        raise KeyError(f"unknown general parameter {attr!r}")
    x = _finite_number("database", attr, value)
    if attr in ("sarcomere_length", "specific_tension", "k1", "kT", "cT") and not x > 0:
        raise ValidationError("database", attr, value, "must be > 0")
    if attr == "viscosity" and not x >= 0:
        raise ValidationError("database", attr, value, "must be >= 0")
    return x


#: general parameters the muscle editor changes (the original BuildMuscles'
#: Muscles menu: "Change specific tension", "Edit tendon properties")
MUSCLE_EDITABLE_GENERAL = ("specific_tension", "cT", "kT", "LrT")


def with_general_parameters(db: "FiberTypeDatabase", values: dict) -> "FiberTypeDatabase | None":
    """A copy of *db* with the general parameters *values* (attr -> number or
    text) set by the entry rules, or None when no value changes.

    Raises
    ------
    ValidationError
        Naming the first refused field and value; *db* is untouched.
    """
    checked = {attr: check_general_entry(attr, v) for attr, v in values.items()}
    changed = {a: v for a, v in checked.items() if v != getattr(db.general, a)}
    if not changed:
        return None
    out = db.copy()
    for attr, v in changed.items():
        setattr(out.general, attr, v)
    return out


# ---------------------------------------------------------------------------
# Database
# ---------------------------------------------------------------------------

class FiberTypeDatabase(NamedCollection):
    """A list of fiber types, one set of general parameters and a comment.

    Attributes
    ----------
    fiber_types : list of FiberType
        In database order.
    general : GeneralParameters
    path : str or None
        Where it was loaded from or last saved to.
    load_report : list of str
        What was filled in or converted while reading.
    """

    kind = "fiber-types"
    _kind = "fiber type"

    def _items(self) -> list:
        return self.fiber_types

    def __init__(self, fiber_types=None, general=None, path=None):
        self.fiber_types: list[FiberType] = list(fiber_types or [])
        self.general: GeneralParameters = general or GeneralParameters()
        self.path = path
        self.load_report: list[str] = []

    def __repr__(self) -> str:
        names = ", ".join(repr(f.name) for f in self.fiber_types)
        return f"FiberTypeDatabase([{names}], sarcomere_length={self.general.sarcomere_length:g} um)"

    def ranked_names(self) -> list[str]:
        """Named fiber types in recruitment-rank order (ties keep database order)."""
        named = [ft for ft in self.fiber_types if ft.name]
        return [ft.name for ft in sorted(named, key=lambda f: f.recruitment_rank)]

    # -- state (for undo) -----------------------------------------------------
    def get_state(self) -> dict:
        return {"fiber_types": [ft.to_dict() for ft in self.fiber_types],
                "general": self.general.to_dict()}

    def set_state(self, state: dict) -> None:
        self.fiber_types = [FiberType.from_dict(d) for d in state["fiber_types"]]
        self.general = GeneralParameters.from_dict(state["general"])

    def __eq__(self, other) -> bool:
        return isinstance(other, FiberTypeDatabase) and self.get_state() == other.get_state()

    def copy(self) -> "FiberTypeDatabase":
        db = FiberTypeDatabase(path=self.path)
        db.set_state(copy.deepcopy(self.get_state()))
        return db

    # -- edits -----------------------------------------------------------------
    def add_copy(self, source: str | int | None = None, name: str | None = None) -> FiberType:
        """Append a copy of fiber type *source* (default: the first, or a new
        default type when the database is empty) under a new unique name."""
        from .limits import MAX_FIBER_TYPES, check_room
        check_room("fiber-type database", "fiber types", len(self.fiber_types), 1, MAX_FIBER_TYPES)
        if self.fiber_types:
            src = self[source] if source is not None else self.fiber_types[0]
            ft = src.copy()
        else:
            ft = default_fiber_type()
        ft.name = self.unique_name(name or ft.name or "New")
        self.fiber_types.append(ft)
        return ft

    def set_sarcomere_length(self, value, rescale: bool = True) -> None:
        """Change the optimal sarcomere length (um); with *rescale*, rescale
        every fiber type's FL_omega and PE2 (Lr2 /= s, k2 *= s, s = new/old)."""
        new = check_general_entry("sarcomere_length", value)
        old = self.general.sarcomere_length
        if rescale and old > 0 and new != old:
            s = new / old
            omegas = [rescaled_fl_omega(ft.FL_omega, ft.FL_beta, ft.FL_rho, old, new) for ft in self.fiber_types]
            for ft, w in zip(self.fiber_types, omegas):
                if ft.FL_omega > 0 and not (math.isfinite(w) and w > 0):
                    raise ValidationError("database", "sarcomere length", value,
                                          f"rescaling from {old:g} um makes FL_omega of {ft.label} "
                                          f"{w:.4g}; it must stay > 0")
            self.general.Lr2 /= s
            self.general.k2 *= s
            for ft, w in zip(self.fiber_types, omegas):
                ft.FL_omega = w
        self.general.sarcomere_length = new

    def entry_problems(self) -> list[str]:
        """Every value outside the entry tier (SPEC 1.4), for the load report."""
        out = self.general.entry_problems()
        for ft in self.fiber_types:
            out += ft.entry_problems()
        return out

    def check_names(self) -> None:
        """Refuse duplicate names among named fiber types (SPEC 1.4)."""
        dup = self.duplicate_names()
        if dup:
            raise ValidationError("fiber-type database", "Fiber_Type_Name", dup,
                                  "names must be unique among named fiber types")

    def saved_fiber_types(self) -> list[FiberType]:
        """The fiber types a save writes: named columns only."""
        return [ft for ft in self.fiber_types if ft.name]

    def save(self, path) -> list[str]:
        """Save atomically; the format follows the extension (.json or .mat).
        Returns the files written."""
        from .io import save_fiber_types
        written = save_fiber_types(self, path)
        self.path = str(path)
        return written


def default_fiber_type() -> FiberType:
    """The original's empty fiber type: Fmin 0.5, Fmax 2, everything else 0."""
    return FiberType()
