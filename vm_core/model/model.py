"""The runnable muscle model (SPEC section 8)."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import kernel as K
from .inputs import (MAX_SPAN_S, check_frequency, check_hmax, check_length, check_mode, check_step,
                     check_trace, clip_activation)
from .spec import ModelError, ModelSpec

L_RANGE = (0.5, 1.8)
DEFAULT_HMAX = 1e-3


@dataclass
class SimResult:
    """Time series of one run. Attributes are named after the CSV columns."""
    time: np.ndarray
    force: np.ndarray             # N
    activation: np.ndarray        # clipped input activation
    force_f0: np.ndarray          # F0
    fascicle_length: np.ndarray   # L0
    fascicle_velocity: np.ndarray  # L0/s
    frequency: np.ndarray | None = None
    out_of_range: bool = False
    out_of_range_intervals: list = field(default_factory=list)   # [(t_start, t_end), ...]
    warnings: list = field(default_factory=list)

    COLUMNS = ("time", "force", "activation", "force_f0", "fascicle_length",
               "fascicle_velocity")

    def columns(self):
        return {c: getattr(self, c) for c in self.COLUMNS}


def _ranges(time, L, lo=L_RANGE[0], hi=L_RANGE[1]):
    bad = ~((L >= lo) & (L <= hi))
    out = []
    if not bad.any():
        return out
    idx = np.flatnonzero(np.diff(np.concatenate(([0], bad.astype(np.int8), [0]))))
    for a, b in zip(idx[0::2], idx[1::2]):
        out.append((float(time[a]), float(time[b - 1])))
    return out


def _plan_of(state):
    """The integrator's bookkeeping from a saved state (older states: zeros)."""
    plan = np.zeros(K.PLAN_SIZE)
    saved = np.asarray(state.get("plan", ()), dtype=float).ravel()[:K.PLAN_SIZE]
    plan[:saved.shape[0]] = saved
    return plan


def _check_inputs(time, length, activation, frequency, needs_frequency):
    """The SPEC 1.5 input rules (one implementation: :mod:`.inputs`)."""
    return check_trace(time, length, activation, frequency, needs_frequency)


class Model:
    """A muscle model with one recruitment strategy.

    Use ``simulate`` for whole traces, ``reset``/``step`` for control loops.
    ``mode`` is 'fast' (compiled fixed step, default) or 'reference'
    (scipy Radau, analytic Jacobian, tight tolerances).
    """

    def __init__(self, spec: ModelSpec, initial="equilibrium", mode="fast",
                 hmax=DEFAULT_HMAX, rtol=1e-9, atol=1e-11, method="BDF"):
        if initial not in ("equilibrium", "closed-form"):
            raise ModelError("initial must be 'equilibrium' or 'closed-form'")
        self.spec = spec
        self.initial = initial
        self.mode = check_mode(mode)
        self.hmax = check_hmax(hmax)
        self.rtol = rtol
        self.atol = atol
        self.method = method
        self.G, self.TP, self.UT, self.UP, self.UTHR = spec.arrays()
        self._f0 = float(self.G[K.G_F0])      # (step() runs in a 1 kHz loop)
        self._needs_f = spec.strategy == "intramuscular-fes"
        self._A = self._new_cache()     # the units' Af cache (integrator state)
        self._dA = np.zeros(2 * self.TP.shape[0])
        self._C = np.zeros(2 * self.TP.shape[0])
        self._dC = np.zeros(2 * self.TP.shape[0])
        self._y = None
        self._plan = np.zeros(K.PLAN_SIZE)
        self._last = None     # (lmt cm, u, f) of the previous step call
        self._time = 0.0

    # ---- descriptive -----------------------------------------------------
    name = property(lambda self: self.spec.name)
    strategy = property(lambda self: self.spec.strategy)
    outputs = property(lambda self: list(self.spec.outputs))
    f0 = property(lambda self: self._f0)
    L0 = property(lambda self: float(self.G[K.G_L0]))
    lmax = property(lambda self: float(self.G[K.G_LMAX]))
    needs_frequency = property(lambda self: self._needs_f)

    def __repr__(self):
        return (f"<Model {self.spec.name!r} {self.spec.strategy} {self.spec.n_units} units, "
                f"F0 {self.f0:.4g} N, mode {self.mode}>")

    def copy(self, **kw):
        args = dict(initial=self.initial, mode=self.mode, hmax=self.hmax, rtol=self.rtol,
                    atol=self.atol, method=self.method)
        args.update(kw)
        m = Model(self.spec, **args)
        if self._y is not None:
            m.set_state(self.get_state())
        return m

    # ---- state -----------------------------------------------------------
    def initial_state(self, length_m):
        return K.init_state(self.G, self.TP, self.UT, float(length_m) * 100.0,
                            self.initial == "equilibrium")

    def passive_length(self, length_m):
        """Fascicle length (L0) at passive equilibrium for musculotendon length (m)."""
        return float(K.passive_equilibrium(self.G, float(length_m) * 100.0))

    def reset(self, length, activation=0.0, frequency=0.0):
        """Start a step loop at the initial state for musculotendon length (m)."""
        length = check_length(length)
        u = clip_activation(activation)
        f = check_frequency(frequency)
        self._y = self.initial_state(length)
        self._last = (length * 100.0, u, f)
        self._plan = np.zeros(K.PLAN_SIZE)
        self._A = self._new_cache()
        self._time = 0.0
        return float(K.tendon(self.G, self._last[0], self._y[0])[0]) * self.f0

    def get_state(self) -> dict:
        """Full state (a copy): restoring it continues a run bit for bit."""
        if self._y is None:
            raise ModelError("the model has no state yet: call reset(length) first")
        return {"y": self._y.copy(), "last": tuple(self._last), "time": self._time,
                "plan": self._plan.copy(), "cache": self._A.copy()}

    def set_state(self, state: dict):
        self._y = np.array(state["y"], dtype=float, copy=True)
        self._last = tuple(state["last"])
        self._time = float(state["time"])
        self._plan, self._A = self._integrator_state(state)

    def _new_cache(self):
        return np.zeros(K.work_size(self.TP.shape[0], self.UT.shape[0]))

    def _integrator_state(self, state):
        """plan and Af cache from a saved state; a state without a usable
        cache gets an empty one, refilled from y at the next step."""
        plan = _plan_of(state)
        A = self._new_cache()
        cache = state.get("cache")
        if cache is not None and np.shape(cache) == A.shape:
            A[:] = cache
        else:
            plan[4] = 0.0       # "unit filters staggered, cache filled": no
        return plan, A

    @property
    def state_vector(self):
        return None if self._y is None else self._y.copy()

    def step(self, dt, length, activation, frequency=None):
        """Advance dt seconds, inputs linear from the previous call's values to
        these; returns the force in N. (Always the fast integrator.)"""
        if self._y is None:
            raise ModelError("call reset(length) before step()")
        where = f" at t = {self._time + float(dt) if isinstance(dt, (int, float)) else dt!r}"
        dt = check_step(dt, where)
        if self._time + dt > MAX_SPAN_S:
            raise ModelError(f"a run may last at most {MAX_SPAN_S:g} s since reset(); t would be "
                             f"{self._time + dt:g} s (call reset() to start a new run)")
        lmt = check_length(length, where) * 100.0
        u = clip_activation(activation, where)
        if frequency is None:
            if self._needs_f:
                raise ModelError("intramuscular FES needs a stimulus frequency input (pps)")
            f = 0.0
        else:
            f = check_frequency(frequency, where)
        l0, u0, f0 = self._last
        fse = K.fast_advance(dt, l0, lmt, u0, u, f0, f, self._y, self.G, self.TP, self.UT,
                             self.UP, self.UTHR, self.hmax, self._A, self._dA, self._C,
                             self._dC, self._plan)
        self._last = (lmt, u, f)
        self._time += dt
        return fse * self._f0

    @property
    def fascicle_length(self):
        return float(self._y[0])

    @property
    def fascicle_velocity(self):
        return float(self._y[1])

    # ---- whole traces ----------------------------------------------------
    def simulate(self, time, length, activation, frequency=None, mode=None, state=None):
        """Run a trace (length in m). The initial state is the model's initial
        state at length[0] unless ``state`` (from get_state) is given."""
        mode = self.mode if mode is None else check_mode(mode)
        time, length, activation, frequency = _check_inputs(
            time, length, activation, frequency, self.needs_frequency)
        lmt = length * 100.0
        u = np.clip(activation, 0.0, 1.0)
        if state is not None:
            y = np.array(state["y"], dtype=float, copy=True)
            plan, A = self._integrator_state(state)
        else:
            y = self.initial_state(length[0])
            plan = np.zeros(K.PLAN_SIZE)
            A = self._new_cache()
        if mode == "fast":
            n = time.shape[0]
            of = np.empty(n)
            oL = np.empty(n)
            oV = np.empty(n)
            K.fast_run(time, lmt, u, frequency, y, self.G, self.TP, self.UT, self.UP,
                       self.UTHR, self.hmax, of, oL, oV, plan, A)
        else:
            of, oL, oV, y = self._reference(time, lmt, u, frequency, y)
            plan[4] = 0.0    # y is synchronous: the fast mode refills its cache from it
        self._y = y
        self._plan = plan
        self._A = A
        self._last = (lmt[-1], u[-1], frequency[-1])
        self._time = float(time[-1])
        return self._result(time, of, oL, oV, u, frequency)

    def _result(self, time, of, oL, oV, u, frequency):
        bad_num = ~(np.isfinite(of) & np.isfinite(oL) & np.isfinite(oV))
        warnings = []
        if bad_num.any():
            warnings.append("non-finite values were replaced by 0")
            of = np.where(np.isfinite(of), of, 0.0)
            oL = np.where(np.isfinite(oL), oL, 0.0)
            oV = np.where(np.isfinite(oV), oV, 0.0)
        rng = _ranges(time, oL)
        if rng:
            warnings.append("fascicle length outside 0.5..1.8 L0 during " + ", ".join(
                f"{a:g}-{b:g} s" for a, b in rng))
        return SimResult(time=time, force=of * self.f0, activation=u, force_f0=of,
                         fascicle_length=oL, fascicle_velocity=oV,
                         frequency=frequency if self.needs_frequency else None,
                         out_of_range=bool(rng), out_of_range_intervals=rng,
                         warnings=warnings)

    def _reference(self, time, lmt, u, freq, y0):
        from scipy.integrate import solve_ivp
        G, TP, UT, UP, UTHR = self.G, self.TP, self.UT, self.UP, self.UTHR
        n = time.shape[0]
        if n == 1:
            fse = K.tendon(G, lmt[0], y0[0])[0]
            return np.array([fse]), np.array([y0[0]]), np.array([y0[1]]), y0

        def fun(t, y):
            return K.ref_rhs(t, y, time, lmt, u, freq, G, TP, UT, UP, UTHR)

        def jac(t, y):
            return K.ref_jac(t, y, time, lmt, u, freq, G, TP, UT, UP, UTHR)
        dtmin = float(np.min(np.diff(time)))
        sol = solve_ivp(fun, (time[0], time[-1]), y0, method=self.method, jac=jac,
                        t_eval=time, rtol=self.rtol, atol=self.atol,
                        max_step=min(1e-3, dtmin), first_step=min(1e-6, dtmin))
        if sol.status != 0 or sol.y.shape[1] != n:
            raise ModelError(f"reference solver failed: {sol.message}")
        Y = sol.y
        of = np.array([K.tendon(G, lmt[k], Y[0, k])[0] for k in range(n)])
        return of, Y[0].copy(), Y[1].copy(), Y[:, -1].copy()
