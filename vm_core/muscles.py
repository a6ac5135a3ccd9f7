"""Muscles, their fiber-type allocations, and the muscle database (SPEC 2).

A :class:`MuscleDatabase` refers to a :class:`~vm_core.fibertypes.FiberTypeDatabase`
and lists muscles.  Each :class:`Muscle` holds, per fiber-type name, an
:class:`Allocation`: the fraction of muscle PCSA, the number of units, the
unit PCSAs (fractions of the whole muscle) and the apportioning method.
"""
from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field

from .apportion import apportion, format_method, parse_method
from .errors import MappingError, ValidationError
from .fibertypes import FiberTypeDatabase, GeneralParameters, _finite_number, stored_number
from .limits import (LMAX_PLAUSIBLE, MAX_UNITS_PER_TYPE, check_unit_count, lmax_buildable,
                     lmax_plausible, unit_count_rule)
from .naming import NamedCollection

DENSITY = 1.06  # g/cm^3

#: strategy key -> (label, original Recruitment_Type string)
RECRUITMENT = {
    "natural-discrete-bc": ("Natural Discrete (Brown & Cheng)", "Natural"),
    "natural-discrete": ("Natural Discrete", "Natural Discrete (s-function)"),
    "natural-continuous": ("Natural Continuous", "Natural Continuous (s-function)"),
    "intramuscular-fes": ("Intramuscular FES", "Intramuscular FES (s-function)"),
}
RECRUITMENT_FROM_ORIGINAL = {orig: key for key, (_l, orig) in RECRUITMENT.items()}
RECRUITMENT_FROM_ORIGINAL["FES"] = "intramuscular-fes"

#: output key -> original Additional_Outports string
OUTPUTS = {
    "activation": "Activation",
    "force_f0": "Force (Fo)",
    "fascicle_length": "Fascicle Length (Lo)",
    "fascicle_velocity": "Fascicle Velocity (Lo/s)",
}
OUTPUTS_FROM_ORIGINAL = {v: k for k, v in OUTPUTS.items()}

#: (attribute, label, unit, description) of the editable muscle fields.
MUSCLE_FIELDS = [
    ("name", "Muscle name", "", "unique name; rows without a name are not saved"),
    ("mass", "Mass", "g", "wet mass of the muscle belly"),
    ("L0", "Fascicle L0", "cm", "optimal fascicle length"),
    ("L0T", "Tendon L0T", "cm", "tendon + aponeurosis length at F0"),
    ("Lpath", "Lpath", "cm", "maximal whole-musculotendon path length"),
    ("Ur", "Ur", "", "activation at which the last unit is recruited"),
]
MUSCLE_LABELS = {a: l for a, l, _u, _d in MUSCLE_FIELDS}
MUSCLE_UNITS = {a: u for a, _l, u, _d in MUSCLE_FIELDS}
MUSCLE_DESCRIPTIONS = {a: d for a, _l, _u, d in MUSCLE_FIELDS}

SUM_TOLERANCE = 0.01


@dataclass
class Allocation:
    """One fiber type's share of one muscle.

    Attributes
    ----------
    fraction : float
        Fraction P of muscle PCSA, 0..1.
    n_units : int
        Number of motor units N.
    units : list of float
        Unit PCSAs as fractions of the whole muscle PCSA (length N).
    method : {"default", "geometric", "equal", "manual"}
    g : float
        Fractional increase of the geometric method.
    """

    fraction: float = 0.0
    n_units: int = 0
    units: list = field(default_factory=list)
    method: str = "default"
    g: float = 0.0

    @property
    def method_string(self) -> str:
        return format_method(self.method, self.g)

    @property
    def used(self) -> bool:
        return self.fraction > 0 or self.n_units > 0

    def to_dict(self) -> dict:
        return {"fraction": self.fraction, "n_units": self.n_units, "method": self.method_string,
                "units": list(self.units)}

    @classmethod
    def from_dict(cls, d: dict, owner: str = "muscle", fiber_type: str = "") -> "Allocation":
        """From a file's (or a snapshot's) dict.  Refuses, naming *owner* and
        *fiber_type*: a fraction that is not a number, n_units that is not a
        whole number 0..1000, and a units list whose length differs from
        n_units (or is not a list of numbers)."""
        if not isinstance(d, dict):
            raise ValidationError(owner, fiber_type or "fiber type", type(d).__name__,
                                  "must be an object with fraction, n_units, method, units")
        P = stored_number(owner, f"PCSA fraction of {fiber_type}", d["fraction"])
        N = check_unit_count(owner, fiber_type, d["n_units"])
        units = d.get("units", [])
        if not isinstance(units, (list, tuple)):
            raise ValidationError(owner, f"units of {fiber_type}", type(units).__name__, "must be a list of numbers")
        if len(units) > MAX_UNITS_PER_TYPE:
            raise ValidationError(owner, f"unit list of {fiber_type}", f"{len(units)} values", unit_count_rule())
        if len(units) != N:
            raise ValidationError(owner, f"unit list of {fiber_type}", f"{len(units)} values",
                                  f"must hold n_units = {N} values")
        units = [stored_number(owner, f"unit {k + 1} of {fiber_type}", x) for k, x in enumerate(units)]
        try:
            m, g = parse_method(str(d.get("method", "default")))
        except ValueError as e:
            raise ValidationError(owner, f"method of {fiber_type}", d.get("method"), str(e)) from None
        return cls(P, N, units, m, g)

    def text(self) -> str:
        """The original's "P/N" cell text."""
        return f"{self.fraction:g}/{self.n_units:d}"


@dataclass
class Muscle:
    """One muscle: morphometry (g, cm), Ur and per-fiber-type allocations."""

    name: str = ""
    mass: float = 100.0
    L0: float = 10.0
    L0T: float = 10.0
    Lpath: float = 22.0
    Ur: float = 0.8
    alloc: dict = field(default_factory=dict)

    def __repr__(self) -> str:
        used = ", ".join(f"{n}: {a.text()}" for n, a in self.alloc.items() if a.used)
        return (f"Muscle({self.name!r}, mass={self.mass:g} g, L0={self.L0:g} cm, L0T={self.L0T:g} cm, "
                f"Lpath={self.Lpath:g} cm, Ur={self.Ur:g}, {{{used}}})")

    @property
    def label(self) -> str:
        return f"muscle {self.name!r}" if self.name else "unnamed muscle"

    def allocation(self, ft_name: str) -> Allocation:
        """The allocation of *ft_name* (a fresh empty one when absent; not stored)."""
        return self.alloc.get(ft_name) or Allocation()

    def to_dict(self) -> dict:
        return {"name": self.name, "mass": self.mass, "L0": self.L0, "L0T": self.L0T,
                "Lpath": self.Lpath, "Ur": self.Ur,
                "fiber_types": {n: a.to_dict() for n, a in self.alloc.items() if a.used}}

    @classmethod
    def from_dict(cls, d: dict) -> "Muscle":
        """From a file's (or a snapshot's) dict; see :meth:`Allocation.from_dict`."""
        if not isinstance(d, dict):
            raise ValidationError("muscle", "fields", type(d).__name__, "must be an object of named fields")
        m = cls(str(d.get("name", "")))
        for attr in ("mass", "L0", "L0T", "Lpath", "Ur"):
            if attr not in d:
                raise ValidationError(m.label, attr, None, "is missing")
            setattr(m, attr, stored_number(m.label, attr, d[attr]))
        fts = d.get("fiber_types", {})
        if not isinstance(fts, dict):
            raise ValidationError(m.label, "fiber_types", type(fts).__name__, "must be an object keyed by fiber type")
        for n, a in fts.items():
            al = Allocation.from_dict(a, m.label, str(n))
            if al.used:
                m.alloc[str(n)] = al
        return m

    def entry_problems(self) -> list[str]:
        """Morphometry values outside the entry tier (kept on load, reported)."""
        out = []
        for attr in ("mass", "L0", "L0T", "Lpath", "Ur"):
            try:
                check_muscle_entry(self, attr, getattr(self, attr))
            except ValidationError as e:
                out.append(f"{self.label}: {MUSCLE_LABELS[attr]} = {getattr(self, attr)!r}: {e.rule}")
        return out

    def copy(self) -> "Muscle":
        return copy.deepcopy(self)


@dataclass(frozen=True)
class Derived:
    """Derived quantities of a muscle: PCSA (cm^2), F0 (N), Lmax (L0)."""

    pcsa: float
    f0: float
    lmax: float


def muscle_pcsa(mass: float, L0: float) -> float:
    """PCSA = mass / (1.06 L0), cm^2 (mass in g, L0 in cm)."""
    return mass / (DENSITY * L0) if L0 > 0 else float("nan")


def softplus(x: float) -> float:
    """ln(exp(x) + 1) without overflow."""
    return x + math.log1p(math.exp(-x)) if x > 0 else math.log1p(math.exp(x))


def passive_force(fascicle_length: float, lmax: float, general: GeneralParameters) -> float:
    """PE1 at V = 0 (F0): c1 k1 ln(exp((L/Lmax - Lr1)/k1) + 1)."""
    g = general
    return g.c1 * g.k1 * softplus((fascicle_length / lmax - g.Lr1) / g.k1)


def tendon_length_at_force(force_f0: float, general: GeneralParameters) -> float:
    """Tendon length (L0T) carrying *force_f0*: the inverse of the SE curve,
    kT ln(exp(F/(cT kT)) - 1) + LrT.  NaN when undefined (F <= 0)."""
    g = general
    y = force_f0 / (g.cT * g.kT)
    if not y > 0:
        return float("nan")
    return g.kT * (y + math.log(-math.expm1(-y))) + g.LrT  # stable for large and small y


def muscle_lmax(Lpath: float, L0: float, L0T: float, general: GeneralParameters) -> float:
    """Maximal fascicle length in L0: the tendon carries only the passive
    force at Lmax (SPEC 2.1).  NaN when the parameters make it undefined."""
    try:
        if not L0 > 0:
            return float("nan")
        lse = tendon_length_at_force(passive_force(1.0, 1.0, general), general)
        return (Lpath - L0T * lse) / L0
    except (ZeroDivisionError, OverflowError, ValueError):
        return float("nan")


def derived(muscle: Muscle, general: GeneralParameters) -> Derived:
    """PCSA, F0 and Lmax of *muscle* with the database's general parameters."""
    pcsa = muscle_pcsa(muscle.mass, muscle.L0)
    return Derived(pcsa, pcsa * general.specific_tension,
                   muscle_lmax(muscle.Lpath, muscle.L0, muscle.L0T, general))


def check_muscle_entry(muscle: Muscle, attr: str, value):
    """Entry rules of SPEC 2.2 for the muscle fields; returns the clean value."""
    if attr == "name":
        return "" if value is None else str(value).strip()   # spaces alone are no name
    label = MUSCLE_LABELS.get(attr, attr)
    if attr == "L0T" and (value is None or (isinstance(value, str) and not value.strip())):
        return 0.1
    x = _finite_number(muscle.label, label, value)
    if attr in ("mass", "L0", "L0T", "Lpath") and not x > 0:
        raise ValidationError(muscle.label, label, value, f"must be > 0 {MUSCLE_UNITS[attr]}".strip())
    if attr == "Ur" and not 0 < x < 1:
        raise ValidationError(muscle.label, label, value, "must satisfy 0 < Ur < 1")
    if attr not in MUSCLE_LABELS:
        raise KeyError(f"unknown muscle field {attr!r}")
    return x


def parse_fraction_units(text: str, owner: str = "muscle", ft: str = "") -> tuple[float, int]:
    """Parse the original's "P/N" cell text ("0.5/2"); "0.5" keeps N unknown (-1)."""
    s = str(text).strip()
    label = f"PCSA/units of {ft}" if ft else "PCSA/units"
    if "/" in s:
        p, n = s.split("/", 1)
    else:
        p, n = s, None
    P = _finite_number(owner, label, p)
    if n is None:
        return P, -1
    return P, check_unit_count(owner, ft, n.strip())


@dataclass
class SaveIssue:
    """A problem found before save or export, with the choices it offers.

    kind is 'duplicate-names' (choices: cancel), 'fractions' (rescale / as-is /
    cancel), 'units' (rescale / as-is / cancel), 'lmax' (as-is / cancel: a
    derived Lmax outside 0.5..1.8 L0, the message naming the muscles) or
    'zero-units' (continue / cancel).
    """

    kind: str
    message: str
    choices: tuple
    muscle: int | None = None
    fiber_type: str | None = None


class MuscleDatabase(NamedCollection):
    """A list of muscles on a fiber-type database.

    Attributes
    ----------
    fiber_type_db : FiberTypeDatabase
    fiber_type_path : str
        As stored (relative to the muscle file where possible).
    muscles : list of Muscle
    recruitment : str
        One of :data:`RECRUITMENT`'s keys.
    outputs : list of str
        Additional outputs, keys of :data:`OUTPUTS`.
    comments : str
    """

    kind = "muscles"
    _kind = "muscle"
    _default_name = "Muscle"

    def _items(self) -> list:
        return self.muscles

    def __init__(self, fiber_type_db: FiberTypeDatabase | None = None, muscles=None,
                 fiber_type_path: str = "", path=None):
        self.fiber_type_db = fiber_type_db if fiber_type_db is not None else FiberTypeDatabase()
        self.fiber_type_path = fiber_type_path
        self.muscles: list[Muscle] = list(muscles or [])
        self.recruitment = "natural-discrete"
        self.outputs: list[str] = []
        self.comments = ""
        self.version = "4.0"
        self.default_apportion_method = "default"
        self.path = path
        self.load_report: list[str] = []

    def __repr__(self) -> str:
        return (f"MuscleDatabase({[m.name for m in self.muscles]}, fiber types {self.columns()}, "
                f"recruitment={self.recruitment!r})")

    @property
    def general(self) -> GeneralParameters:
        return self.fiber_type_db.general

    # -- columns ---------------------------------------------------------------
    def columns(self) -> list[str]:
        """Every named fiber type in rank order (ties keep database order)."""
        return self.fiber_type_db.ranked_names()

    def used_columns(self) -> list[str]:
        """Fiber types to which some muscle gives P > 0 or N > 0."""
        return [n for n in self.columns() if any(m.allocation(n).used for m in self.muscles)]

    def used_names(self) -> list[str]:
        """Every fiber-type name used by some muscle, known to the database or not."""
        out = []
        for m in self.muscles:
            for n, a in m.alloc.items():
                if a.used and n not in out:
                    out.append(n)
        return out

    def rank(self, ft_name: str) -> float:
        return self.fiber_type_db[ft_name].recruitment_rank

    def derived(self, muscle: int | str | Muscle) -> Derived:
        m = muscle if isinstance(muscle, Muscle) else self[muscle]
        return derived(m, self.general)

    # -- state (for undo) --------------------------------------------------------
    def get_state(self) -> dict:
        return {"muscles": [m.to_dict() for m in self.muscles], "recruitment": self.recruitment,
                "outputs": list(self.outputs), "comments": self.comments,
                "fiber_type_path": self.fiber_type_path, "fiber_type_db": self.fiber_type_db,
                "fiber_type_state": self.fiber_type_db.get_state()}

    def set_state(self, state: dict) -> None:
        self.muscles = [Muscle.from_dict(d) for d in state["muscles"]]
        self.recruitment = state["recruitment"]
        self.outputs = list(state["outputs"])
        self.comments = state["comments"]
        self.fiber_type_path = state["fiber_type_path"]
        self.fiber_type_db = state["fiber_type_db"]
        self.fiber_type_db.set_state(copy.deepcopy(state["fiber_type_state"]))

    def __eq__(self, other) -> bool:
        if not isinstance(other, MuscleDatabase):
            return False
        a, b = self.get_state(), other.get_state()
        a.pop("fiber_type_db"), b.pop("fiber_type_db")
        return a == b

    # -- muscle edits ----------------------------------------------------------
    def set_muscle_field(self, i: int, attr: str, value) -> None:
        m = self.muscles[i]
        setattr(m, attr, check_muscle_entry(m, attr, value))

    def _alloc_for_edit(self, m: Muscle, ft: str) -> Allocation:
        if ft not in self.fiber_type_db:
            raise KeyError(f"no fiber type {ft!r} in the fiber-type database")
        if ft not in m.alloc:
            m.alloc[ft] = Allocation(method=self.default_apportion_method
                                     if self.default_apportion_method in ("default", "equal") else "default")
        return m.alloc[ft]

    def _fill(self, a: Allocation, ft: str) -> None:
        a.units = apportion(a.method, a.fraction, a.n_units, self.rank(ft), a.g, ft)

    def set_fraction_units(self, i: int, ft: str, fraction, n_units=None) -> str | None:
        """Set P (and N) of fiber type *ft* in muscle *i*, re-apportioning by
        the type's method (SPEC 2.2).  Returns a message when the method fell
        back to default, else None."""
        m = self.muscles[i]
        label = f"PCSA/units of {ft}"
        P = _finite_number(m.label, label, fraction)
        if not 0 <= P <= 1:
            raise ValidationError(m.label, f"PCSA fraction of {ft}", fraction, "must satisfy 0 <= P <= 1")
        old = m.allocation(ft)
        if n_units is None or n_units == -1:
            N = old.n_units
        else:
            N = check_unit_count(m.label, ft, n_units)   # the limit, before allocating
        if N == 0 and P != 0:
            raise ValidationError(m.label, f"units of {ft}", N,
                                  "0 units only with PCSA fraction 0 (give P/N, e.g. 0.5/2)")
        a = self._alloc_for_edit(m, ft)
        msg = None
        if a.fraction == 0 and a.n_units == 0:
            a.method = "default"
        if a.method == "manual":
            s = sum(a.units)
            if N != a.n_units or s == 0:
                if N > 0 and P > 0:
                    msg = f"{m.label}, {ft}: manual units could not be kept; apportioned by default"
                    a.method = "default"
            else:
                a.units = [u * P / s for u in a.units]
        a.fraction, a.n_units = P, N
        if a.method != "manual":
            self._fill(a, ft)
        elif len(a.units) != N:
            a.units = (a.units + [0.0] * N)[:N]
        return msg

    def set_unit(self, i: int, ft: str, k: int, value) -> None:
        """Set unit *k* of *ft* in muscle *i*; the type becomes manual and P
        becomes the sum of its units."""
        m = self.muscles[i]
        x = _finite_number(m.label, f"unit {k + 1} of {ft}", value)
        a = self._alloc_for_edit(m, ft)
        if not 0 <= k < a.n_units:
            raise IndexError(f"{ft} has {a.n_units} units in {m.label}")
        if x < 0 or x > 1:
            raise ValidationError(m.label, f"unit {k + 1} of {ft}", value, "must satisfy 0 <= PCSA fraction <= 1")
        a.units[k] = x
        a.method = "manual"
        a.fraction = sum(a.units)

    def apply_method(self, muscles, fiber_types, method: str, g: float = 0.0) -> None:
        """Apportion *fiber_types* of *muscles* (indices) by *method*."""
        if method not in ("default", "geometric", "equal"):
            raise ValueError(f"cannot apply method {method!r}")
        if method == "geometric":
            g = _finite_number("apportioning", "fractional increase", g)
            if not g > -1:
                raise ValidationError("apportioning", "fractional increase", g, "must be > -1")
        gg = g if method == "geometric" else 0.0
        plan = []            # computed first: a refusal (e.g. a g that overflows) changes nothing
        for i in muscles:
            m = self.muscles[i]
            for ft in fiber_types:
                if ft not in m.alloc and ft not in self.fiber_type_db:
                    continue
                a = m.alloc.get(ft) or Allocation()
                plan.append((m, ft, apportion(method, a.fraction, a.n_units, self.rank(ft), gg, ft)))
        for m, ft, units in plan:
            a = self._alloc_for_edit(m, ft)
            a.method, a.g, a.units = method, gg, units

    def add_muscle(self, muscle: Muscle | None = None, index: int | None = None) -> int:
        from .limits import MAX_MUSCLES, check_room
        check_room("muscle database", "muscles", len(self.muscles), 1, MAX_MUSCLES)
        m = muscle.copy() if muscle is not None else Muscle()
        if index is None:
            index = len(self.muscles)
        self.muscles.insert(index, m)
        return index

    def paste_muscle(self, muscle: Muscle, index: int | None = None, rename: bool = True) -> int:
        """Insert a muscle from another database; fiber types matched by name.
        Refuses (MappingError) when it uses fiber types this database lacks."""
        missing = [n for n, a in muscle.alloc.items() if a.used and n not in self.fiber_type_db]
        if missing:
            raise MappingError(f"{muscle.label} uses fiber types {missing} that "
                               f"{self.fiber_type_path or 'this fiber-type database'} lacks")
        m = muscle.copy()
        m.alloc = {n: a for n, a in m.alloc.items() if n in self.fiber_type_db}
        if rename:
            m.name = self.unique_name(m.name)
        return self.add_muscle(m, index)

    # -- checks ----------------------------------------------------------------
    def save_issues(self, indices=None) -> list[SaveIssue]:
        """The checks of SPEC 2.2 before save or export, in the order to ask."""
        out: list[SaveIssue] = []
        dup = self.duplicate_names()
        if dup:
            out.append(SaveIssue("duplicate-names", f"Muscle names must be unique: {', '.join(dup)}",
                                 ("cancel",)))
        idx = range(len(self.muscles)) if indices is None else indices
        for i in idx:
            m = self.muscles[i]
            if not m.name:
                continue
            s = sum(a.fraction for n, a in m.alloc.items())
            if abs(s - 1) > SUM_TOLERANCE:
                out.append(SaveIssue("fractions", f"The fiber-type PCSA fractions of {m.label} sum to {s:.4g}, "
                                     "not 1", ("rescale", "as-is", "cancel"), i))
            for ft, a in m.alloc.items():
                if a.n_units and abs(sum(a.units) - a.fraction) > SUM_TOLERANCE:
                    out.append(SaveIssue("units", f"The units of {ft} in {m.label} sum to {sum(a.units):.4g}, "
                                         f"not its fraction {a.fraction:.4g}", ("rescale", "as-is", "cancel"),
                                         i, ft))
        odd = self.implausible_lmax(idx)
        if odd:
            lo, hi = LMAX_PLAUSIBLE
            out.append(SaveIssue("lmax", "Lmax outside the plausible " f"{lo:g}..{hi:g} L0 (check L0, L0T and "
                                 "Lpath): " + ", ".join(f"{self.muscles[i].name} ({lm:.4g})" for i, lm in odd),
                                 ("as-is", "cancel")))
        zero = [f"{self.muscles[i].name}/{ft} unit {k + 1}" for i in idx if self.muscles[i].name
                for ft, a in self.muscles[i].alloc.items() if a.fraction > 0
                for k, u in enumerate(a.units) if u == 0]
        if zero:
            out.append(SaveIssue("zero-units", "Motor units with PCSA 0: " + ", ".join(zero[:20])
                                 + (" ..." if len(zero) > 20 else ""), ("continue", "cancel")))
        return out

    def lmax_plausible(self, i: int) -> bool:
        """True when muscle *i*'s derived Lmax lies in [0.5, 1.8] L0 (rows
        outside it are marked; save and export ask, naming them)."""
        return lmax_plausible(self.derived(self.muscles[i]).lmax)

    def implausible_lmax(self, indices=None) -> list[tuple[int, float]]:
        """(index, Lmax) of the named muscles whose Lmax is not plausible."""
        idx = range(len(self.muscles)) if indices is None else indices
        out = []
        for i in idx:
            m = self.muscles[i]
            if m.name:
                lm = self.derived(m).lmax
                if not lmax_plausible(lm):
                    out.append((i, lm))
        return out

    def rescale_fractions(self, i: int) -> None:
        """Scale the fractions of muscle *i* (and their units) to sum to 1."""
        m = self.muscles[i]
        s = sum(a.fraction for a in m.alloc.values())
        if s <= 0:
            raise ValidationError(m.label, "PCSA fractions", s, "cannot rescale fractions that sum to 0")
        for a in m.alloc.values():
            a.fraction /= s
            a.units = [u / s for u in a.units]

    def rescale_units(self, i: int, ft: str) -> None:
        """Scale the units of *ft* in muscle *i* to sum to its fraction."""
        m = self.muscles[i]
        a = m.alloc[ft]
        s = sum(a.units)
        if s <= 0:
            if a.method == "manual":
                a.method = "default"
            self._fill(a, ft)
            return
        a.units = [u * a.fraction / s for u in a.units]

    def fiber_types_to_apportion(self, indices, selected=None) -> list[str]:
        """The fiber types an Apportion of muscles *indices* applies to: the
        *selected* ones, else every fiber type any of them uses (rank order)."""
        if selected:
            return [ft for ft in self.columns() if ft in selected]
        return [ft for ft in self.columns() if any(self.muscles[i].allocation(ft).used for i in indices)]

    def apply_save_choice(self, issue: SaveIssue, choice: str) -> bool:
        """Carry out *choice* for *issue*; returns False when the save must stop."""
        if choice not in issue.choices:
            raise ValueError(f"{choice!r} is not one of {issue.choices}")
        if choice == "cancel":
            return False
        if choice == "rescale":
            if issue.kind == "fractions":
                self.rescale_fractions(issue.muscle)
            elif issue.kind == "units":
                self.rescale_units(issue.muscle, issue.fiber_type)
        return True

    def check_for_model(self, name: str) -> list[str]:
        """Build-time checks of muscle *name*: raises ValidationError for what
        makes a model impossible; returns warnings (units with PCSA 0)."""
        dup = self.duplicate_names()
        if name in dup:
            raise ValidationError(f"muscle {name!r}", "Muscle_Name", name, "muscle names must be unique")
        i = self.index(name)
        m = self.muscles[i]
        for attr in ("mass", "L0", "L0T", "Lpath", "Ur"):
            check_muscle_entry(m, attr, getattr(m, attr))
        from .domain import check_general
        check_general(self.general.to_dict(), "general parameters of the fiber-type database")
        lmax = self.derived(m).lmax
        if not lmax_buildable(lmax):
            raise ValidationError(m.label, "Lmax", lmax, "must be finite and > 0 L0: the path Lpath cannot "
                                  "hold the tendon (check L0, L0T and Lpath)")
        used = [ft for ft, a in m.alloc.items() if a.fraction > 0]
        if not used:
            raise ValidationError(m.label, "PCSA fractions", 0, "at least one fiber type needs P > 0")
        for ft in used:
            if ft not in self.fiber_type_db:
                raise ValidationError(m.label, "fiber type", ft, "is not in the fiber-type database")
            self.fiber_type_db[ft].check_for_model()
        warnings = []
        for iss in self.save_issues([i]):
            if iss.kind != "duplicate-names":
                warnings.append(iss.message)
        return warnings

    def check_stored_units(self) -> list[str]:
        """Types whose stored units no longer match their default/geometric/equal rule."""
        out = []
        for m in self.muscles:
            for ft, a in m.alloc.items():
                if a.method == "manual" or not a.n_units or ft not in self.fiber_type_db:
                    continue
                try:
                    want = apportion(a.method, a.fraction, a.n_units, self.rank(ft), a.g, ft)
                except ValidationError as e:
                    out.append(str(e))
                    continue
                if len(a.units) != len(want) or any(abs(x - y) > 1e-6 for x, y in zip(a.units, want)):
                    out.append(f"{m.label}, {ft}: stored unit PCSAs do not follow its "
                               f"'{a.method_string}' rule (kept as stored)")
        return out

    # -- fiber-type database change (SPEC 2.3) -----------------------------------
    def mapping_needed(self, new_db: FiberTypeDatabase) -> tuple[list[str], list[str]]:
        """(used names missing from *new_db*, names of *new_db* available to map them to).

        Raises
        ------
        MappingError
            When too few fiber types are available.
        """
        used = self.used_names()
        missing = [n for n in used if n not in new_db]
        available = [n for n in new_db.ranked_names() if n not in used]
        if len(missing) > len(available):
            raise MappingError(
                f"the new fiber-type database has {len(available)} fiber type{'s' if len(available) != 1 else ''} "
                f"free for the "
                f"{len(missing)} used types it lacks ({', '.join(missing)}); the old database is kept")
        return missing, available

    def change_fiber_type_db(self, new_db: FiberTypeDatabase, mapping: dict | None = None,
                             path: str = "") -> None:
        """Switch to *new_db*; *mapping* maps each missing used name to a new one."""
        missing, available = self.mapping_needed(new_db)
        mapping = dict(mapping or {})
        for n in missing:
            if n not in mapping:
                raise MappingError(f"fiber type {n!r} is used but missing from the new database: map it to one of "
                                   f"{available}")
        targets = [mapping[n] for n in missing]
        if len(set(targets)) != len(targets) or any(t not in available for t in targets):
            raise MappingError(f"each missing fiber type must map to a different one of {available}")
        new_muscles = []
        for m in self.muscles:
            nm = m.copy()
            nm.alloc = {}
            for n, a in m.alloc.items():
                target = mapping.get(n, n)
                if target in new_db:
                    nm.alloc[target] = copy.deepcopy(a)
            new_muscles.append(nm)
        old_db = self.fiber_type_db
        self.fiber_type_db = new_db
        try:
            for m in new_muscles:
                for ft, a in m.alloc.items():
                    if a.method != "manual" and a.n_units:
                        self._fill(a, ft)
        except ValidationError:
            self.fiber_type_db = old_db
            raise
        self.muscles = new_muscles
        self.fiber_type_path = path or new_db.path or ""

    # -- files -----------------------------------------------------------------
    def saved_muscles(self) -> list[Muscle]:
        return [m for m in self.muscles if m.name]

    def save(self, path, replace_fiber_types: bool = False) -> list[str]:
        """Save atomically (.json or .mat by extension).  Duplicate names are
        refused; other checks are the caller's (see :meth:`save_issues`).

        A .mat save also writes a .mat copy of a .json (or shipped) fiber-type
        database beside the file (see :func:`vm_core.io.mat_fiber_type_plan`);
        a different existing file of that name is replaced only with
        *replace_fiber_types*.  Returns the files written (this one first).
        """
        dup = self.duplicate_names()
        if dup:
            raise ValidationError("muscle database", "Muscle_Name", dup, "muscle names must be unique")
        from .io import save_muscles
        written = save_muscles(self, path, replace_fiber_types=replace_fiber_types)
        self.path = str(path)
        return written
