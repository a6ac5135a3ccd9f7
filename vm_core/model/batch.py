"""Many models (muscles or parameter sets) in one call of the C kernel, on threads."""
from __future__ import annotations

import os

import numpy as np

from . import _vmkernel as CK
from . import layout as K
from .inputs import check_hmax
from .model import DEFAULT_HMAX, Model, _check_inputs
from .spec import ModelError


def _cores():
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def simulate_batch(models, time, length, activation, frequency=None, hmax=None,
                   threads=None, output="force"):
    """Run every model of ``models`` over the same time grid with the fast
    integrator of :class:`Model`, spread over ``threads`` threads in C
    (default: every core; the GIL is released). A model may appear several
    times; each entry gets its own run from its initial state at length[0].

    length, activation, frequency: 1-D (shared by all models) or 2-D
    (one row per model). Returns an array (n_models, n_samples) of force in N
    (``output="force"``) or in F0 (``output="force_f0"``); ``output="all"``
    gives a dict of such arrays: force, force_f0, fascicle_length,
    fascicle_velocity.
    """
    models = list(models)
    if not models:
        raise ModelError("simulate_batch needs at least one model")
    for m in models:
        if not isinstance(m, Model):
            raise ModelError("simulate_batch takes Model objects (build_model / load_model)")
    if output not in ("force", "force_f0", "all"):
        raise ModelError(f"output must be 'force', 'force_f0' or 'all' (got {output!r})")
    M = len(models)
    time = np.asarray(time, dtype=float).ravel()
    n = time.shape[0]

    def rows(x, name, default=None):
        """A row shared by every model (1-D, kept 1-D: no copy per model) or one per model."""
        if x is None:
            x = default
        a = np.asarray(x, dtype=float)
        if a.shape != (n,) and a.shape != (M, n):
            raise ModelError(f"{name} must have shape ({n},) or ({M}, {n}), got {a.shape}")
        return a
    needs_f = any(m.needs_frequency for m in models)
    if needs_f and frequency is None:
        raise ModelError("intramuscular FES needs a stimulus frequency input (pps)")
    LG = rows(length, "length")
    UG = rows(activation, "activation")
    FG = rows(frequency, "frequency", np.zeros(n))

    def row(a, k):
        return a if a.ndim == 1 else a[k]
    shared = LG.ndim == 1 and UG.ndim == 1 and FG.ndim == 1
    for k in range(1 if shared else M):     # the input rules once per distinct row
        _check_inputs(time, row(LG, k), row(UG, k), row(FG, k), False)
    time = np.ascontiguousarray(time)
    LG = np.ascontiguousarray(LG * 100.0)
    UG = np.ascontiguousarray(np.clip(UG, 0.0, 1.0))
    FG = np.ascontiguousarray(FG)
    h = check_hmax(hmax if hmax is not None else models[0].hmax or DEFAULT_HMAX)
    if threads is None:
        threads = _cores()
    threads = int(threads)
    if threads < 1:
        raise ModelError(f"threads must be >= 1 (got {threads})")
    try:
        sims = [CK.KernelSim(m._km, h) for m in models]
    except ValueError as e:
        raise ModelError(f"hmax: {e}") from None
    for k, (m, s) in enumerate(zip(models, sims)):
        s.reset(row(LG, k)[0], row(UG, k)[0], row(FG, k)[0], m.initial == "equilibrium")
    OUT = np.empty((M, n))
    OUTL = np.empty((M, n))
    OUTV = np.empty((M, n))
    CK.batch_run(sims, time, LG, UG, FG, OUT, OUTL, OUTV, threads)
    F0 = np.array([m.G[K.G_F0] for m in models])
    if output == "force_f0":
        return OUT
    if output == "all":
        return {"force": OUT * F0[:, None], "force_f0": OUT,
                "fascicle_length": OUTL, "fascicle_velocity": OUTV}
    return OUT * F0[:, None]
