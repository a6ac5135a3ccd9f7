"""Shared helpers of the simulator tests: fixture muscles through the core,
reference traces, cached runs."""
from __future__ import annotations

from functools import lru_cache

import numpy as np

import vm_core
from vm_core.muscles import Allocation, Muscle, MuscleDatabase

from ..conftest import REFERENCE as REF

TRACES = REF / "traces"
TRACE_MUSCLES = {"Brachialis": "Brachialis", "Song_App_E": "Song App E",
                 "Soleus-like": "Soleus-like"}
STRATS = ("natural-discrete-bc", "natural-discrete", "natural-continuous", "intramuscular-fes")


@lru_cache(maxsize=None)
def human_fiber_types():
    return vm_core.load(REF / "human_fiber_types.mat")


def make_muscle(name, mass, L0, L0T, Lpath, Ur, allocs):
    """A muscle with the given unit PCSAs per fiber type: {type name: [unit fractions]}."""
    m = Muscle(name, mass, L0, L0T, Lpath, Ur)
    m.alloc = {k: Allocation(float(sum(v)), len(v), [float(x) for x in v], "manual") for k, v in allocs.items()}
    return m


def mdb_with(muscles, ftdb=None, recruitment="natural-discrete"):
    mdb = MuscleDatabase(ftdb or human_fiber_types(), list(muscles))
    mdb.recruitment = recruitment
    return mdb


def read_trace(muscle, strategy, protocol):
    return trace(f"{muscle.replace(' ', '_')}.{strategy}.{protocol}.csv")


def trace_files():
    return sorted(TRACES.glob("*.csv"))


@lru_cache(maxsize=None)
def sample_db():
    return vm_core.load(REF / "sample_muscles_original_layout.mat")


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


def _default_app_db(name, mass, L0, L0T, Lpath, alloc):
    """A muscle apportioned by the core's default (rank) rule: alloc {type: (P, N)}."""
    mdb = mdb_with([Muscle(name, mass, L0, L0T, Lpath, 0.8)])
    for ft, (P, N) in alloc.items():
        mdb.set_fraction_units(0, ft, P, N)
    return mdb


def appendix_e_db(n_units=30):
    """Manual Appendix E: human S 60 %, F 40 %, default apportioning (rank rule)."""
    return _default_app_db("AppE", 122.4, 13.8, 4.2, 18.4, {"S": (0.6, n_units), "F": (0.4, n_units)})


def appendix_f_db():
    """Manual Appendix F: human S 30 % in 10 units, F 70 % in 5 units."""
    return _default_app_db("AppF", 614.4, 16.3, 17.0, 32.9, {"S": (0.3, 10), "F": (0.7, 5)})
