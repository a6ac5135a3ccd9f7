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
        try:
            u = d["units"]
            return cls(name=d["name"], strategy=normalize_strategy(d["strategy"]),
                       muscle={k: float(v) for k, v in d["muscle"].items()},
                       general={k: float(d["general"][k]) for k in GENERAL_FIELDS},
                       types=[dict(t) for t in d["types"]],
                       unit_type=[int(i) for i in u["type"]],
                       unit_pcsa=[float(x) for x in u["pcsa"]],
                       unit_threshold=[float(x) for x in u["threshold"]],
                       outputs=list(d.get("outputs", [])))
        except (KeyError, TypeError) as e:
            raise ModelError(f"model description is incomplete: missing {e}") from None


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
    """SPEC 1.4 build tier (used when the database object offers no check)."""
    name = t["name"]

    def bad(field_, rule):
        raise ModelError(f"fiber type {name!r}: {field_} = {t[field_]!r} {rule}")
    for f_ in ("FL_omega", "FL_beta", "FL_rho", "bV", "af", "nf0", "Tf3", "TL", "f05"):
        if not t[f_] > 0:
            bad(f_, "must be > 0")
    if not t["Vmax"] < 0:
        bad("Vmax", "must be < 0")
    for f_ in ("Tf1", "Tf2", "Tf4"):
        if not t[f_] >= 0:
            bad(f_, "must be >= 0")
    if t["aS1"] != t["aS2"] and not t["TS"] > 0:
        bad("TS", "must be > 0 when the type has sag")
    if t["cY"] != 0:
        for f_ in ("VY", "TY"):
            if not t[f_] > 0:
                bad(f_, "must be > 0 when the type has yield")
    for k in TYPE_FIELDS:
        if not math.isfinite(t[k]):
            bad(k, "must be finite")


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
    return ModelSpec(name=str(muscle.name), strategy=strategy, muscle=mus, general=general,
                     types=types, unit_type=ut, unit_pcsa=up, unit_threshold=uthr,
                     outputs=outputs, warnings=warnings)
