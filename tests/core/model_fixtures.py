"""Shared helpers of the simulator tests: fixture muscles without the database
layer (a tiny scipy.io reader), reference traces, cached runs."""
from __future__ import annotations

import os
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import scipy.io as sio

REF = Path(os.environ.get("VM_REFERENCE", "/work/shared/reference"))
TRACES = REF / "traces"

_FT_MAP = {"name": "Fiber_Type_Name", "recruitment_rank": "Recruitment_Rank", "f05": "F0_5",
           "fmin": "Fmin", "fmax": "Fmax", "v05": "V0_5"}
_GEN_MAP = {"sarcomere_length": "Sarcomere_Length", "specific_tension": "Specific_Tension",
            "viscosity": "Viscosity"}


def read_fiber_types(path):
    d = sio.loadmat(str(path), squeeze_me=True, struct_as_record=False)
    fts = []
    for f in np.atleast_1d(d["Fiber_Type_Database"]):
        ns = SimpleNamespace()
        for k in f._fieldnames:
            v = getattr(f, k)
            try:
                v = float(v)
            except (TypeError, ValueError):
                pass
            setattr(ns, k, v)
        for a, b in _FT_MAP.items():
            v = getattr(f, b)
            setattr(ns, a, v if isinstance(v, str) else float(v))
        fts.append(ns)
    g = d["FTD_General_Parameters"]
    gen = SimpleNamespace(**{k: float(getattr(g, k)) for k in
                             ("c1", "k1", "Lr1", "c2", "k2", "Lr2", "cT", "kT", "LrT")})
    for a, b in _GEN_MAP.items():
        setattr(gen, a, float(getattr(g, b)))

    class FTDB(SimpleNamespace):
        def __getitem__(self, name):
            for ft in self.fiber_types:
                if ft.name == name:
                    return ft
            raise KeyError(name)
    return FTDB(fiber_types=fts, general=gen)


def make_muscle(name, mass, L0, L0T, Lpath, Ur, allocs):
    """allocs: {type name: list of unit PCSA fractions}"""
    al = {k: SimpleNamespace(fraction=float(sum(v)), n_units=len(v), units=list(map(float, v)))
          for k, v in allocs.items()}
    return SimpleNamespace(name=name, mass=mass, L0=L0, L0T=L0T, Lpath=Lpath, Ur=Ur, alloc=al)


class MDB(SimpleNamespace):
    def __getitem__(self, name):
        for m in self.muscles:
            if m.name == name:
                return m
        raise KeyError(name)


def read_sample_muscles(path=REF / "sample_muscles_original_layout.mat", ftdb=None):
    ftdb = ftdb or read_fiber_types(REF / "human_fiber_types.mat")
    d = sio.loadmat(str(path), squeeze_me=True, struct_as_record=False)
    names = list(d["Muscle_Model_Parameters"].Fiber_Type_Names)
    muscles = []
    for mm in np.atleast_1d(d["Muscle_Morph"]):
        nu = np.atleast_1d(mm.Number_Units).astype(int)
        up = np.atleast_2d(mm.Unit_PCSA)
        if up.shape[1] != len(names):
            up = up.reshape(-1, len(names))
        fr = np.atleast_1d(mm.Fractional_PCSA)
        al = {}
        for i, n in enumerate(names):
            al[n] = SimpleNamespace(fraction=float(fr[i]), n_units=int(nu[i]),
                                    units=[float(x) for x in up[:nu[i], i]])
        muscles.append(SimpleNamespace(name=mm.Muscle_Name, mass=float(mm.Mass), L0=float(mm.L0),
                                       L0T=float(mm.L0T), Lpath=float(mm.Lpath), Ur=float(mm.Ur),
                                       alloc=al))
    return MDB(fiber_type_db=ftdb, muscles=muscles, recruitment="natural-discrete", outputs=[])


def mdb_with(muscles, ftdb=None, recruitment="natural-discrete"):
    ftdb = ftdb or read_fiber_types(REF / "human_fiber_types.mat")
    return MDB(fiber_type_db=ftdb, muscles=list(muscles), recruitment=recruitment, outputs=[])


def read_trace(muscle, strategy, protocol):
    fn = TRACES / f"{muscle.replace(' ', '_')}.{strategy}.{protocol}.csv"
    a = np.genfromtxt(fn, delimiter=",", names=True)
    return a


def trace_files():
    return sorted(TRACES.glob("*.csv"))


# ---------------------------------------------------------------------------
# cached runs (tests share them within a session)
# ---------------------------------------------------------------------------
from functools import lru_cache  # noqa: E402

TRACE_MUSCLES = {"Brachialis": "Brachialis", "Song_App_E": "Song App E",
                 "Soleus-like": "Soleus-like"}
STRATS = ("natural-discrete-bc", "natural-discrete", "natural-continuous", "intramuscular-fes")


@lru_cache(maxsize=None)
def sample_db():
    try:
        import vm_core
        return vm_core.load(REF / "sample_muscles_original_layout.mat")
    except Exception:   # database layer unavailable: the tiny reader
        return read_sample_muscles()


@lru_cache(maxsize=None)
def trace(fname):
    return np.genfromtxt(TRACES / fname, delimiter=",", names=True)


@lru_cache(maxsize=None)
def trace_run(fname, mode):
    from vm_core.model import build_model
    mus, strat, _prot = fname[:-4].split(".")
    a = trace(fname)
    m = build_model(sample_db(), TRACE_MUSCLES[mus], recruitment=strat, mode=mode)
    r = m.simulate(a["time"], a["length"], a["activation"], a["frequency"])
    return m.f0, r


def appendix_e_db(n_units=30):
    """Manual Appendix E: human S 60 %, F 40 %, default apportioning (rank rule)."""
    def default(P, R, N):
        s = sum(R + i for i in range(1, N + 1))
        return [P * (R + k) / s for k in range(1, N + 1)]
    m = make_muscle("AppE", 122.4, 13.8, 4.2, 18.4, 0.8,
                    {"S": default(0.6, 2, n_units), "F": default(0.4, 3, n_units)})
    return mdb_with([m])


def appendix_f_db():
    def default(P, R, N):
        s = sum(R + i for i in range(1, N + 1))
        return [P * (R + k) / s for k in range(1, N + 1)]
    m = make_muscle("AppF", 614.4, 16.3, 17.0, 32.9, 0.8,
                    {"S": default(0.3, 2, 10), "F": default(0.7, 3, 5)})
    return mdb_with([m])
