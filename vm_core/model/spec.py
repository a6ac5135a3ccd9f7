"""Numeric description of one muscle model (everything the simulator needs).

A :class:`ModelSpec` is built from a muscle database (``from_database``) or
read from an exported model file (``from_dict``); it holds plain numbers in
the databases' own units and turns them into the flat arrays of
:mod:`vm_core.model.layout` (``arrays()``; the C kernel reads them).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np

from .. import domain
from ..errors import ValidationError
from ..limits import MAX_FIBER_TYPES, MAX_UNITS_PER_TYPE
from ..muscles import muscle_lmax, muscle_pcsa
from . import layout as K

STRATEGIES = ("natural-discrete-bc", "natural-discrete", "natural-continuous",
              "intramuscular-fes")
OUTPUTS = ("activation", "force_f0", "fascicle_length", "fascicle_velocity")
STRATEGY_LABELS = {
    "natural-discrete-bc": "Natural Discrete (Brown & Cheng)",
    "natural-discrete": "Natural Discrete",
    "natural-continuous": "Natural Continuous",
    "intramuscular-fes": "Intramuscular FES",
}

GENERAL_FIELDS = ("sarcomere_length", "specific_tension", "viscosity", "c1", "k1", "Lr1",
                  "c2", "k2", "Lr2", "cT", "kT", "LrT")
TYPE_FIELDS = ("FL_omega", "FL_beta", "FL_rho", "Vmax", "cV0", "cV1", "aV0", "aV1", "aV2",
               "bV", "af", "nf0", "nf1", "TL", "Tf1", "Tf2", "Tf3", "Tf4", "aS1", "aS2",
               "TS", "cY", "VY", "TY", "fmin", "fmax", "f05")
_MS = ("TL", "Tf1", "Tf2", "Tf3", "Tf4", "TS", "TY")
_TP_COL = {"FL_omega": K.T_OMEGA, "FL_beta": K.T_BETA, "FL_rho": K.T_RHO, "Vmax": K.T_VMAX,
           "cV0": K.T_CV0, "cV1": K.T_CV1, "aV0": K.T_AV0, "aV1": K.T_AV1, "aV2": K.T_AV2,
           "bV": K.T_BV, "af": K.T_AF, "nf0": K.T_NF0, "nf1": K.T_NF1, "TL": K.T_TL,
           "Tf1": K.T_TF1, "Tf2": K.T_TF2, "Tf3": K.T_TF3, "Tf4": K.T_TF4, "aS1": K.T_AS1,
           "aS2": K.T_AS2, "TS": K.T_TS, "cY": K.T_CY, "VY": K.T_VY, "TY": K.T_TY,
           "fmin": K.T_FMIN, "fmax": K.T_FMAX, "f05": K.T_F05}


class ModelError(ValueError):
    """A model cannot be built, loaded or run with the given inputs."""


def normalize_strategy(s) -> str:
    if s is None:
        return None
    t = str(s).strip().lower().replace("_", "-").replace(" ", "-")
    aliases = {"natural": "natural-discrete-bc", "bc": "natural-discrete-bc",
               "brown-cheng": "natural-discrete-bc", "nd": "natural-discrete",
               "nc": "natural-continuous", "fes": "intramuscular-fes"}
    t = aliases.get(t, t)
    if t not in STRATEGIES:
        raise ModelError(f"unknown recruitment strategy {s!r}; expected one of "
                         + ", ".join(STRATEGIES))
    return t


def derived_values(mass, L0, L0T, Lpath, general):
    """PCSA (cm^2), F0 (N), Lmax (L0) as SPEC 2.1 (the database's own rules)."""
    g = SimpleNamespace(**general)
    pcsa = muscle_pcsa(mass, L0)
    return pcsa, pcsa * g.specific_tension, muscle_lmax(Lpath, L0, L0T, g)


@dataclass
class ModelSpec:
    name: str
    strategy: str
    muscle: dict            # mass, L0, L0T, Lpath, Ur (database units)
    general: dict           # GENERAL_FIELDS
    types: list             # dicts: name, rank, fraction, TYPE_FIELDS (database units)
    unit_type: list         # index into types, rank order
    unit_pcsa: list
    unit_threshold: list
    outputs: list = field(default_factory=list)
    warnings: list = field(default_factory=list)

    # ------------------------------------------------------------------
    def derived(self):
        """(PCSA cm^2, F0 N, Lmax L0) of this muscle."""
        m = self.muscle
        return derived_values(m["mass"], m["L0"], m["L0T"], m["Lpath"], self.general)

    pcsa = property(lambda self: self.derived()[0])
    f0 = property(lambda self: self.derived()[1])
    lmax = property(lambda self: self.derived()[2])

    @property
    def n_units(self):
        return len(self.unit_type)

    def arrays(self):
        g = self.general
        m = self.muscle
        pcsa, f0, lmax = derived_values(m["mass"], m["L0"], m["L0T"], m["Lpath"], g)
        G = np.zeros(K.NG)
        G[K.G_L0] = m["L0"]
        G[K.G_L0T] = m["L0T"]
        G[K.G_LMAX] = lmax
        G[K.G_F0] = f0
        G[K.G_MASS] = m["mass"]
        G[K.G_C1] = g["c1"]
        G[K.G_K1] = g["k1"]
        G[K.G_LR1] = g["Lr1"]
        G[K.G_C2] = g["c2"]
        G[K.G_K2] = g["k2"]
        G[K.G_LR2] = g["Lr2"]
        G[K.G_CT] = g["cT"]
        G[K.G_KT] = g["kT"]
        G[K.G_LRT] = g["LrT"]
        G[K.G_ETA] = g["viscosity"]
        G[K.G_UR] = m["Ur"]
        G[K.G_STRAT] = STRATEGIES.index(self.strategy)
        G[K.G_KM] = f0 / (m["mass"] / 2000.0) / (m["L0"] / 100.0)
        nt = len(self.types)
        TP = np.zeros((nt, K.NTP))
        for i, t in enumerate(self.types):
            for name, col in _TP_COL.items():
                v = float(t[name])
                if name in _MS:
                    v /= 1000.0
                TP[i, col] = v
            TP[i, K.T_P] = t["fraction"]
            TP[i, K.T_HASSAG] = 0.0 if t["aS1"] == t["aS2"] else 1.0
            TP[i, K.T_HASYIELD] = 0.0 if t["cY"] == 0 else 1.0
        UT = np.asarray(self.unit_type, dtype=np.int64)
        UP = np.asarray(self.unit_pcsa, dtype=np.float64)
        UTHR = np.asarray(self.unit_threshold, dtype=np.float64)
        return G, TP, UT, UP, UTHR

    # ------------------------------------------------------------------
    def to_dict(self) -> dict:
        return {
            "name": self.name, "strategy": self.strategy, "outputs": list(self.outputs),
            "muscle": dict(self.muscle), "general": dict(self.general),
            "types": [dict(t) for t in self.types],
            "units": {"type": [int(i) for i in self.unit_type],
                      "pcsa": [float(x) for x in self.unit_pcsa],
                      "threshold": [float(x) for x in self.unit_threshold]},
            "derived": dict(zip(("pcsa", "f0", "lmax"), self.derived())),
        }

    @classmethod
    def from_dict(cls, d: dict) -> "ModelSpec":
        """Read (and validate) one muscle of a model file.

        Every model file gets the build tier and the plausible ranges
        (:mod:`vm_core.domain`), the size limits and a check of its unit
        table; a refusal is a :class:`ModelError` naming the field.
        """
        if not isinstance(d, dict):
            raise ModelError(f"a muscle entry must be an object, not {type(d).__name__}")
        name = d.get("name")
        if not isinstance(name, str):
            raise ModelError(f"'name' must be text (got {name!r})")
        who = f"muscle {name!r}"
        if "strategy" not in d:
            raise ModelError(f"{who}: 'strategy' is missing")
        strategy = normalize_strategy(d["strategy"]) if isinstance(d["strategy"], str) else \
            normalize_strategy(repr(d["strategy"]))
        outputs = d.get("outputs", [])
        if not isinstance(outputs, list) or any(o not in OUTPUTS for o in outputs):
            raise ModelError(f"{who}: 'outputs' must be a list of {', '.join(OUTPUTS)} (got {outputs!r})")
        muscle = _numbers(who, "muscle", d.get("muscle"), ("mass", "L0", "L0T", "Lpath", "Ur"))
        general = _numbers(who, "general", d.get("general"), GENERAL_FIELDS)
        types = d.get("types")
        if not isinstance(types, list) or not types:
            raise ModelError(f"{who}: 'types' must be a non-empty list of fiber types")
        if len(types) > MAX_FIBER_TYPES:
            raise ModelError(f"{who}: {len(types)} fiber types; at most {MAX_FIBER_TYPES}")
        tlist = []
        for i, t in enumerate(types):
            if not isinstance(t, dict):
                raise ModelError(f"{who}: types[{i}] must be an object, not {type(t).__name__}")
            tname = t.get("name", f"#{i + 1}")
            td = _numbers(who, f"fiber type {tname!r}", t, TYPE_FIELDS + ("fraction",))
            td["name"] = str(tname)
            td["rank"] = _numbers(who, f"fiber type {tname!r}", {"rank": t.get("rank", i)}, ("rank",))["rank"]
            tlist.append(td)
        u = d.get("units")
        if not isinstance(u, dict):
            raise ModelError(f"{who}: 'units' must be an object with type, pcsa and threshold lists")
        cols = {}
        for key in ("type", "pcsa", "threshold"):
            v = u.get(key)
            if not isinstance(v, list):
                raise ModelError(f"{who}: units.{key} must be a list")
            if len(v) > MAX_UNITS_PER_TYPE * len(tlist):
                raise ModelError(f"{who}: units.{key} holds {len(v)} values; at most {MAX_UNITS_PER_TYPE} "
                                 "units per fiber type")
            cols[key] = v
        n = len(cols["type"])
        if n == 0 or len(cols["pcsa"]) != n or len(cols["threshold"]) != n:
            raise ModelError(f"{who}: units.type, units.pcsa and units.threshold must be equally long and "
                             f"not empty (got {n}, {len(cols['pcsa'])}, {len(cols['threshold'])})")
        ut = []
        for k, i in enumerate(cols["type"]):
            if isinstance(i, bool) or not isinstance(i, int) or not 0 <= i < len(tlist):
                raise ModelError(f"{who}: units.type[{k}] = {i!r} must be an index into 'types' "
                                 f"(0..{len(tlist) - 1})")
            ut.append(i)
        if any(b < a for a, b in zip(ut, ut[1:])):
            raise ModelError(f"{who}: units.type must list the units in rank order (non-decreasing)")
        per_type = [ut.count(i) for i in range(len(tlist))]
        if max(per_type) > MAX_UNITS_PER_TYPE:
            raise ModelError(f"{who}: {max(per_type)} units in one fiber type; at most {MAX_UNITS_PER_TYPE}")
        if strategy in ("natural-continuous", "intramuscular-fes") and ut != list(range(len(tlist))):
            raise ModelError(f"{who}: a {strategy} model has one lumped unit per fiber type")
        up = [_unit_number(who, "pcsa", k, x, 0.0, 1.0) for k, x in enumerate(cols["pcsa"])]
        uthr = [_unit_number(who, "threshold", k, x, 0.001, 1e3) for k, x in enumerate(cols["threshold"])]
        spec = cls(name=name, strategy=strategy, muscle=muscle, general=general, types=tlist,
                   unit_type=ut, unit_pcsa=up, unit_threshold=uthr, outputs=list(outputs))
        spec.validate()
        return spec

    def validate(self) -> None:
        """The build tier and the plausible ranges (SPEC 1.4, 1.5) of every
        parameter; :class:`ModelError` naming the fiber type or muscle."""
        who = f"muscle {self.name!r}"
        try:
            domain.check_general(self.general, f"{who}, general parameters")
            for t in self.types:
                domain.check_fiber_type(f"fiber type {t['name']!r}", t)
                if not 0 < t["fraction"] <= 1:
                    raise ValidationError(f"fiber type {t['name']!r}", "PCSA fraction", t["fraction"],
                                          "must satisfy 0 < P <= 1")
            domain.check_muscle(who, self.muscle, self.derived()[2])
        except ValidationError as e:
            raise ModelError(str(e)) from None


def _numbers(who: str, where: str, obj, keys) -> dict:
    if not isinstance(obj, dict):
        raise ModelError(f"{who}: '{where}' must be an object with {', '.join(keys)}")
    out = {}
    for k in keys:
        if k not in obj:
            raise ModelError(f"{who}: {where}: {k} is missing")
        x = _as_number(obj[k], f"{who}: {where}: {k}")
        if not math.isfinite(x):
            raise ModelError(f"{who}: {where}: {k} = {x!r} must be finite")
        out[k] = x
    return out


def _as_number(v, label) -> float:
    """*v* as a float (a JSON number, not a bool), or ModelError naming *label*."""
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ModelError(f"{label} = {v!r} must be a number")
    try:
        return float(v)
    except OverflowError:
        raise ModelError(f"{label} is too large to be a number") from None


def _unit_number(who, key, k, x, lo, hi) -> float:
    v = _as_number(x, f"{who}: units.{key}[{k}]")
    if not (math.isfinite(v) and lo <= v <= hi):
        raise ModelError(f"{who}: units.{key}[{k}] = {v!r} must be between {lo:g} and {hi:g}")
    return v


def _get(obj, name, default=None):
    if isinstance(obj, dict):
        return obj.get(name, default)
    return getattr(obj, name, default)


def _general_dict(general) -> dict:
    return {k: float(_get(general, k)) for k in GENERAL_FIELDS}


def _type_dict(ft, fraction) -> dict:
    d = {"name": str(_get(ft, "name")), "rank": float(_get(ft, "recruitment_rank")),
         "fraction": float(fraction)}
    for k in TYPE_FIELDS:
        d[k] = float(_get(ft, k))
    return d


def check_type_for_model(t: dict):
    """SPEC 1.4 build tier and 1.5 plausible ranges of one fiber type (a dict
    of its values); the rules are :func:`vm_core.domain.check_fiber_type`."""
    try:
        domain.check_fiber_type(f"fiber type {t.get('name')!r}", t)
    except ValidationError as e:
        raise ModelError(str(e)) from None


def from_database(mdb, name, recruitment=None, outputs=None) -> ModelSpec:
    """Build a ModelSpec for muscle ``name`` of a muscle database."""
    try:
        muscle = mdb[name]
    except KeyError as e:
        names = [m.name for m in _get(mdb, "muscles", [])]
        raise ModelError(f"unknown muscle {name!r}; the database has: "
                         + ", ".join(repr(n) for n in names)) from None
    strategy = normalize_strategy(recruitment or _get(mdb, "recruitment") or "natural-discrete-bc")
    if outputs is None:
        outputs = list(_get(mdb, "outputs", []) or [])
    outputs = [o for o in outputs if o in OUTPUTS]
    warnings = []
    chk = getattr(mdb, "check_for_model", None)
    if chk is not None:
        try:
            warnings = list(chk(name) or [])
        except Exception as e:   # ValidationError of the database layer
            raise ModelError(str(e)) from None
    ftdb = mdb.fiber_type_db
    general = _general_dict(ftdb.general)
    if hasattr(mdb, "columns"):
        order = list(mdb.columns())
    else:
        fts = list(ftdb.fiber_types)
        order = [ft.name for ft in sorted(fts, key=lambda f: f.recruitment_rank)]
    types = []
    allocs = []
    for tname in order:
        alloc = muscle.alloc.get(tname) if hasattr(muscle.alloc, "get") else None
        if alloc is None or not float(alloc.fraction) > 0:
            continue
        ft = ftdb[tname]
        cfm = getattr(ft, "check_for_model", None)
        if cfm is not None:
            try:
                cfm()
            except Exception as e:
                raise ModelError(str(e)) from None
        td = _type_dict(ft, alloc.fraction)
        check_type_for_model(td)
        types.append(td)
        allocs.append(alloc)
    if not types:
        raise ModelError(f"muscle {name!r} has no fiber type with a PCSA fraction > 0")
    mus = {"mass": float(muscle.mass), "L0": float(muscle.L0), "L0T": float(muscle.L0T),
           "Lpath": float(muscle.Lpath), "Ur": float(muscle.Ur)}
    for k, v in mus.items():
        if not (math.isfinite(v) and v > 0):
            raise ModelError(f"muscle {name!r}: {k} = {v!r} must be > 0")
    Ur = mus["Ur"]
    if len(types) > MAX_FIBER_TYPES:
        raise ModelError(f"muscle {name!r}: {len(types)} fiber types; at most {MAX_FIBER_TYPES}")
    for tname, a in zip(order, allocs):
        if len(a.units) > MAX_UNITS_PER_TYPE:
            raise ModelError(f"muscle {name!r}: {len(a.units)} units of {tname}; at most {MAX_UNITS_PER_TYPE}")
    ut, up, uthr = [], [], []
    if strategy in ("natural-discrete-bc", "natural-discrete"):
        cum = 0.0
        for i, a in enumerate(allocs):
            for p in a.units:
                cum += float(p)
                ut.append(i)
                up.append(float(p))
                uthr.append(max(0.001, Ur * cum))
        if not ut:
            raise ModelError(f"muscle {name!r} has no motor units")
    else:
        cum = 0.0
        for i, a in enumerate(allocs):
            ut.append(i)
            up.append(float(a.fraction))
            uthr.append(0.001 if i == 0 else max(0.001, Ur * cum))
            cum += float(a.fraction)
    for k, (p, thr) in enumerate(zip(up, uthr)):
        if not (math.isfinite(p) and 0 <= p <= 1 and math.isfinite(thr)):
            raise ModelError(f"muscle {name!r}: unit {k + 1} has PCSA fraction {p!r}; unit PCSAs must be "
                             "finite fractions 0..1 of the muscle")
    spec = ModelSpec(name=str(muscle.name), strategy=strategy, muscle=mus, general=general,
                     types=types, unit_type=ut, unit_pcsa=up, unit_threshold=uthr,
                     outputs=outputs, warnings=warnings)
    spec.validate()
    return spec
