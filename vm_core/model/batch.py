"""Many models (muscles or parameter sets) in one compiled, parallel call."""
from __future__ import annotations

import numpy as np

from . import kernel as K
from .inputs import check_hmax
from .model import DEFAULT_HMAX, Model, _check_inputs
from .spec import ModelError

_PAD = {K.T_OMEGA: 1.0, K.T_BETA: 1.0, K.T_RHO: 1.0, K.T_VMAX: -1.0, K.T_BV: 1.0,
        K.T_AF: 1.0, K.T_NF0: 1.0, K.T_F05: 1.0, K.T_TF3: 1.0, K.T_TS: 1.0, K.T_TY: 1.0,
        K.T_VY: 1.0}


def simulate_batch(models, time, length, activation, frequency=None, hmax=None,
                   threads=None, output="force"):
    """Run every model of ``models`` over the same time grid, spread over the
    cores (numba prange); the fast integrator of :class:`Model`.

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
    M = len(models)
    time = np.asarray(time, dtype=float).ravel()
    n = time.shape[0]

    def rows(x, name, default=None):
        if x is None:
            x = default
        a = np.asarray(x, dtype=float)
        if a.ndim == 1:
            a = np.broadcast_to(a, (M, a.shape[0]))
        if a.shape != (M, n):
            raise ModelError(f"{name} must have shape ({n},) or ({M}, {n}), got {a.shape}")
        return a
    needs_f = any(m.needs_frequency for m in models)
    if needs_f and frequency is None:
        raise ModelError("intramuscular FES needs a stimulus frequency input (pps)")
    LG = rows(length, "length")
    UG = rows(activation, "activation")
    FG = rows(frequency, "frequency", np.zeros(n))
    for k in range(M):
        _check_inputs(time, LG[k], UG[k], FG[k], False)
    LG = np.ascontiguousarray(LG * 100.0)
    UG = np.ascontiguousarray(np.clip(UG, 0.0, 1.0))
    FG = np.ascontiguousarray(FG)
    nt = max(m.TP.shape[0] for m in models)
    nu = max(m.UT.shape[0] for m in models)
    GG = np.stack([m.G for m in models])
    TPS = np.zeros((M, nt, K.NTP))
    for col, v in _PAD.items():
        TPS[:, :, col] = v
    UTS = np.zeros((M, nu), dtype=np.int64)
    UPS = np.zeros((M, nu))
    UTHRS = np.ones((M, nu))
    NUS = np.zeros(M, dtype=np.int64)
    Y0 = np.zeros((M, 3 + nt + 4 * nu))
    for k, m in enumerate(models):
        t_, u_ = m.TP.shape[0], m.UT.shape[0]
        TPS[k, :t_] = m.TP
        UTS[k, :u_] = m.UT
        UPS[k, :u_] = m.UP
        UTHRS[k, :u_] = m.UTHR
        NUS[k] = u_
        y = K.init_state(GG[k], TPS[k], UTS[k, :u_], LG[k, 0], m.initial == "equilibrium")
        Y0[k, :y.shape[0]] = y
    OUT = np.empty((M, n))
    OUTL = np.empty((M, n))
    OUTV = np.empty((M, n))
    h = check_hmax(hmax if hmax is not None else models[0].hmax or DEFAULT_HMAX)
    if threads is not None:
        import numba
        old = numba.get_num_threads()
        numba.set_num_threads(int(threads))
    try:
        K.batch_run(time, LG, UG, FG, Y0, GG, TPS, UTS, UPS, UTHRS, NUS, h, OUT, OUTL, OUTV)
    finally:
        if threads is not None:
            numba.set_num_threads(old)
    if output == "force_f0":
        return OUT
    if output == "all":
        return {"force": OUT * GG[:, K.G_F0][:, None], "force_f0": OUT,
                "fascicle_length": OUTL, "fascicle_velocity": OUTV}
    return OUT * GG[:, K.G_F0][:, None]
