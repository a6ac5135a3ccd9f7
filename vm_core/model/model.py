"""The runnable muscle model (SPEC section 8)."""
from __future__ import annotations

import hashlib
import math
import warnings
from dataclasses import dataclass, field

import numpy as np

from . import _vmkernel as CK
from . import layout as K
from .inputs import (MAX_SPAN_S, MAX_STEP_S, MIN_STEP_S, check_frequency, check_hmax,
                     check_length, check_mode, check_step, check_trace, clip_activation)
from .spec import ModelError, ModelSpec

L_RANGE = (0.5, 1.8)
_INF = math.inf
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


def _check_inputs(time, length, activation, frequency, needs_frequency):
    """The SPEC 1.5 input rules (one implementation: :mod:`.inputs`)."""
    return check_trace(time, length, activation, frequency, needs_frequency)


# get_state() snapshots carry this; set_state() refuses any other (SPEC 8)
STATE_VERSION = f"vm-kernel-{CK.VERSION}"


class Model:
    """A muscle model with one recruitment strategy.

    Use ``simulate`` for whole traces, ``reset``/``step`` for control loops.
    ``mode`` is 'fast' (the C kernel's fixed-step scheme, default) or
    'reference' (scipy BDF on the C kernel's full right-hand side with its
    analytic Jacobian, tight tolerances, restarted at every input switch;
    LSODA or Radau where BDF cannot finish a piece, see ``REFERENCE_CHAIN``;
    ``method="Radau"`` also works).
    """

    def __init__(self, spec: ModelSpec, initial="equilibrium", mode="fast",
                 hmax=DEFAULT_HMAX, rtol=1e-10, atol=1e-11, method="BDF"):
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
        try:
            self._km = CK.KernelModel(self.G, self.TP, self.UT, self.UP, self.UTHR)
            self._sim = CK.KernelSim(self._km, self.hmax)
        except ValueError as e:
            raise ModelError(f"model {spec.name!r}: {e}") from None
        self._f0 = float(self.G[K.G_F0])      # (step() runs in a 1 kHz loop)
        self._needs_f = spec.strategy == "intramuscular-fes"
        self._exact = initial == "equilibrium"
        self._advance = self._sim.advance
        h = hashlib.sha256()
        for a in (self.G, self.TP, self.UT, self.UP, self.UTHR):
            h.update(np.ascontiguousarray(a).tobytes())
        self._fingerprint = h.hexdigest()
        self._started = False     # a state exists (reset, simulate or set_state)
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
        if self._started:
            m.set_state(self.get_state())
        return m

    # ---- state -----------------------------------------------------------
    def initial_state(self, length_m):
        """The initial state vector (layout: csrc/vm_kernel.h) at musculotendon length (m)."""
        y = np.empty(self._km.state_size)
        self._km.init_state(float(length_m) * 100.0, self._exact, y)
        return y

    def passive_length(self, length_m):
        """Fascicle length (L0) at passive equilibrium for musculotendon length (m)."""
        return float(self._km.passive_equilibrium(float(length_m) * 100.0))

    def reset(self, length, activation=0.0, frequency=0.0):
        """Start a step loop at the initial state for musculotendon length (m)."""
        length = check_length(length)
        u = clip_activation(activation)
        f = check_frequency(frequency)
        fse = self._sim.reset(length * 100.0, u, f, self._exact)
        self._started = True
        self._time = 0.0
        return fse * self._f0

    def get_state(self) -> dict:
        """An opaque snapshot of the full state (a copy): ``set_state`` on a
        model of the same muscle, strategy and version continues bit for bit."""
        if not self._started:
            raise ModelError("the model has no state yet: call reset(length) first")
        y = np.empty(self._km.state_size)
        plan = np.empty(CK.PLAN_SIZE)
        cache = np.empty(self._km.cache_size)
        last = np.empty(3)
        self._sim.get_state(y, plan, cache, last)
        return {"version": STATE_VERSION, "model": self._fingerprint,
                "strategy": self.spec.strategy, "y": y, "plan": plan, "cache": cache,
                "last": tuple(float(x) for x in last), "time": self._time}

    def set_state(self, state: dict):
        """Continue from a ``get_state`` snapshot of this model; another
        muscle's, strategy's or version's snapshot raises ValueError."""
        self._load_state(state)
        self._started = True

    def _load_state(self, state):
        if not isinstance(state, dict):
            raise ModelError(f"state: expected a dict from get_state(), got {type(state).__name__}")
        if state.get("version") != STATE_VERSION:
            raise ModelError(f"state: version {state.get('version')!r} is not this "
                             f"simulator's ({STATE_VERSION})")
        if state.get("strategy") != self.spec.strategy:
            raise ModelError(f"state: saved with strategy {state.get('strategy')!r}, "
                             f"this model is {self.spec.strategy}")
        if state.get("model") != self._fingerprint:
            raise ModelError(f"state: saved from another muscle or parameter set, "
                             f"not {self.spec.name!r}")
        try:
            arrs = [np.ascontiguousarray(state[k], dtype=float).ravel()
                    for k in ("y", "plan", "cache", "last")]
            t = float(state["time"])
        except (KeyError, TypeError, ValueError) as e:
            raise ModelError(f"state: damaged ({e})") from None
        if not math.isfinite(t):
            raise ModelError(f"state time: not finite ({t!r})")
        self._sim.set_state(*arrs)      # lengths and finiteness checked (ValueError)
        self._time = t

    @property
    def state_vector(self):
        if not self._started:
            return None
        y = np.empty(self._km.state_size)
        self._sim.get_state(y, np.empty(CK.PLAN_SIZE), np.empty(self._km.cache_size),
                            np.empty(3))
        return y

    def step(self, dt, length, activation, frequency=None):
        """Advance dt seconds, inputs linear from the previous call's values to
        these; returns the force in N. (Always the fast integrator.)"""
        # the 1 kHz path: valid inputs pass SPEC 1.5's rules (the limits of
        # .inputs) in one expression; anything else goes through .inputs'
        # checks, which raise the message naming the input
        try:
            h = float(dt)
            lmt = float(length) * 100.0
            u = float(activation)
            f = 0.0 if frequency is None else float(frequency)
        except (TypeError, ValueError, OverflowError):
            return self._step_checked(dt, length, activation, frequency)
        t = self._time + h
        if not (self._started and MIN_STEP_S <= h <= MAX_STEP_S and t <= MAX_SPAN_S
                and 0.0 < lmt < _INF and -_INF < u < _INF and 0.0 <= f < _INF
                and (frequency is not None or not self._needs_f)):
            return self._step_checked(dt, length, activation, frequency)
        fse = self._advance(h, lmt, 0.0 if u < 0.0 else (1.0 if u > 1.0 else u), f)
        self._time = t
        return fse * self._f0

    def _step_checked(self, dt, length, activation, frequency):
        """step() through the input rules of :mod:`.inputs` (raising their messages)."""
        if not self._started:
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
        fse = self._advance(dt, lmt, u, f)
        self._time += dt
        return fse * self._f0

    @property
    def fascicle_length(self):
        if not self._started:
            raise ModelError("the model has no state yet: call reset(length) first")
        return self._sim.L

    @property
    def fascicle_velocity(self):
        if not self._started:
            raise ModelError("the model has no state yet: call reset(length) first")
        return self._sim.V

    # ---- whole traces ----------------------------------------------------
    def simulate(self, time, length, activation, frequency=None, mode=None, state=None):
        """Run a trace (length in m). The initial state is the model's initial
        state at length[0] unless ``state`` (from get_state) is given."""
        mode = self.mode if mode is None else check_mode(mode)
        time, length, activation, frequency = _check_inputs(
            time, length, activation, frequency, self.needs_frequency)
        lmt = np.ascontiguousarray(length * 100.0)
        u = np.ascontiguousarray(np.clip(activation, 0.0, 1.0))
        frequency = np.ascontiguousarray(frequency)
        time = np.ascontiguousarray(time)
        if state is not None:
            self._load_state(state)
        else:
            self._sim.reset(lmt[0], u[0], frequency[0], self._exact)
        self._started = True
        n = time.shape[0]
        if mode == "fast":
            of = np.empty(n)
            oL = np.empty(n)
            oV = np.empty(n)
            self._sim.run(time, lmt, u, frequency, of, oL, oV)
        else:
            y0 = np.empty(self._km.state_size)
            plan = np.empty(CK.PLAN_SIZE)
            cache = np.empty(self._km.cache_size)
            self._sim.get_state(y0, plan, cache, np.empty(3))
            of, oL, oV, y = self._reference(time, lmt, u, frequency, y0)
            plan[4] = 0.0    # y is synchronous: the fast mode refills its cache from it
            last = np.array([lmt[-1], u[-1], frequency[-1]])
            self._sim.set_state(np.ascontiguousarray(y), plan, cache, last)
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
        """scipy BDF (or ``self.method``) with the analytic Jacobian, restarted at
        every instant where an input crosses a switch of the right-hand side
        (a recruitment threshold: the envelope jumps from 0 to Fmin; FES: the
        sag switch f/f0.5 = 0.1 and U > 0). Each piece evaluates the inputs
        strictly inside it, so its first step already sees the new branch: a
        unit recruited from rest sits exactly on the rise/fall switch
        (f_int = f_eff = 0), and a predictor from before the jump puts Newton
        on the fall branch, then the rise one; when the fall time constant is
        more than about twice the rise one (short fascicles: Tf1 L^2 against
        Tf3 / L) Newton diverges at every step size and BDF ends with
        "Required step size is less than spacing between numbers". A piece
        the method cannot finish within its effort cap is redone with the
        next solver of ``REFERENCE_CHAIN`` (small models: LSODA, then Radau;
        large ones: Radau, then LSODA), all with the analytic Jacobian."""
        from scipy.integrate import solve_ivp
        from scipy.sparse import csc_matrix
        km = self._km
        n = time.shape[0]
        ny = y0.shape[0]
        if n == 1:
            fse = km.tendon(lmt[0], y0[0])
            return np.array([fse]), np.array([y0[0]]), np.array([y0[1]]), y0
        calls = [0, 0, True]    # right-hand side calls of this piece, its cap, sparse J

        class _Stalled(Exception):
            pass

        def fun(t, y):
            calls[0] += 1
            if calls[0] > calls[1]:
                raise _Stalled
            t = lo_hi[0] if t < lo_hi[0] else (lo_hi[1] if t > lo_hi[1] else t)
            dy = np.empty(ny)     # the C kernel's full right-hand side (SPEC 4)
            km.rhs(t, np.ascontiguousarray(y, dtype=float), time, lmt, u, freq, dy, None)
            return dy

        def jac(t, y):      # ... and its analytic Jacobian
            t = lo_hi[0] if t < lo_hi[0] else (lo_hi[1] if t > lo_hi[1] else t)
            dy = np.empty(ny)
            J = np.empty((ny, ny))
            km.rhs(t, np.ascontiguousarray(y, dtype=float), time, lmt, u, freq, dy, J)
            # many units: sparse (each unit's rows touch its own states, L, V and
            # its type's Y), so that the solver's LU costs O(units), not O(units^3)
            # (LSODA takes dense matrices only)
            return csc_matrix(J) if ny >= SPARSE_JAC_MIN and calls[2] else J
        dtmin = float(np.min(np.diff(time)))
        cuts = _switch_times(self.spec.strategy, time, u, freq, self.UTHR, self.TP[:, K.T_F05])
        edges = np.concatenate(([time[0]], cuts, [time[-1]]))
        Y = np.empty((y0.shape[0], n))
        Y[:, 0] = y0
        y = np.array(y0, dtype=float)
        k = 1           # next sample to fill
        lo_hi = [0.0, 0.0]
        for a, b in zip(edges[:-1], edges[1:]):
            kb = int(np.searchsorted(time, b, side="right"))
            t_eval = time[k:kb]
            if t_eval.shape[0] == 0 or t_eval[-1] < b:
                t_eval = np.concatenate((t_eval, [b]))
            span = b - a
            d = min(1e-12 * max(1.0, abs(a), abs(b)), 0.25 * span)
            lo_hi[0], lo_hi[1] = a + d, b - d
            sol = None
            # the whole chain again with a first step of 1 ns if it fails: a piece
            # of a few us between thresholds crossed within one row (an activation
            # step), where every solver's first step of 1 us failed
            for h0 in (min(1e-6, dtmin, span), min(FIRST_STEP_RETRY, span)):
                for method, rate in REFERENCE_CHAIN(self.method, ny):
                    calls[0] = 0
                    calls[1] = int(20000 + rate * span)
                    calls[2] = method != "LSODA"
                    try:
                        with warnings.catch_warnings():   # LSODA's notes on a failed try
                            warnings.simplefilter("ignore", UserWarning)
                            sol = solve_ivp(fun, (a, b), y, method=method, jac=jac,
                                            t_eval=t_eval, rtol=self.rtol, atol=self.atol,
                                            max_step=min(1e-3, dtmin, span), first_step=h0)
                    except _Stalled:
                        sol = None
                        msg = f"no result within {calls[1]} right-hand side calls"
                        continue
                    if sol.status == 0 and sol.y.shape[1] == t_eval.shape[0]:
                        break
                    msg = sol.message
                    sol = None
                if sol is not None:
                    break
            if sol is None:
                raise ModelError(f"reference solver failed between t = {a:.9g} s and "
                                 f"{b:.9g} s: {msg}")
            m = kb - k
            Y[:, k:kb] = sol.y[:, :m]
            y = sol.y[:, -1].copy()
            k = kb
        of = np.array([km.tendon(lmt[j], Y[0, j]) for j in range(n)])
        return of, Y[0].copy(), Y[1].copy(), Y[:, -1].copy()


SWITCH_MERGE = 1e-9     # s: input switches closer than this are one restart
FIRST_STEP_RETRY = 1e-9  # s: the reference mode's first step when a piece failed at 1 us
SPARSE_JAC_MIN = 64     # state size from which the reference mode's Jacobian is sparse
LSODA_MAX_STATES = 200  # state size from which LSODA (dense LU) is the last fallback


def REFERENCE_CHAIN(method, n_states=0):
    """The solvers tried on one piece, each with its effort cap (right-hand side
    calls per simulated second, plus 20000).

    Small models (fewer than LSODA_MAX_STATES states): the chosen method
    (1e5), then LSODA (1e6: its BDF finishes in 1/30 of the calls where
    scipy's BDF crawls through a stiff, barely damped mass-tendon mode: L0
    0.5 cm, L0T 1 % of L0), then Radau (3e6).

    Large models: LSODA takes only a dense Jacobian, and its dense LU grows
    as n^3 (per factorization 0.5 ms at 126 states, 8 ms at 246, 136 ms at
    606), where the sparse LU of BDF and Radau stays O(n). There the chosen
    method gets 3e6 calls per second, then Radau (3e6, sparse), then LSODA
    (1e6) last: pieces of 68- and 103-unit muscles where BDF needs 1.8-1.9e5
    calls per second went to LSODA at the small models' cap and took over
    20 min; BDF finishes them in 8-10 s, within 1e-8 F0 of a BDF run at 10x
    tighter tolerances."""
    if n_states < LSODA_MAX_STATES:
        rates = {"LSODA": 1e6, "Radau": 3e6}
        first = (method, 1e5)
    else:
        rates = {"Radau": 3e6, "LSODA": 1e6}
        first = (method, 3e6)
    return [first] + [(m, r) for m, r in rates.items() if m != method]


def _switch_times(strategy, time, u, freq, uthr, f05):
    """Times strictly inside the run where the piecewise linear inputs cross a
    switch of the right-hand side (see ``Model._reference``), sorted; switches
    closer than SWITCH_MERGE to each other or to the ends are merged."""
    if strategy == "intramuscular-fes":
        levels = [(u, 0.0, True)] + [(freq / f, 0.1, True) for f in np.unique(f05)]
    else:
        levels = [(u, float(x), False) for x in np.unique(uthr) if x < 1.0]
    out = []
    dt = np.diff(time)
    for x, level, strict in levels:
        on = x > level if strict else x >= level
        k = np.flatnonzero(on[1:] != on[:-1])
        if k.shape[0] == 0:
            continue
        x0 = x[k]
        x1 = x[k + 1]
        w = np.clip((level - x0) / (x1 - x0), 0.0, 1.0)
        out.append(time[k] + w * dt[k])
    if not out:
        return np.zeros(0)
    c = np.sort(np.concatenate(out))
    keep = []
    last = time[0]
    for t in c:
        if t - last >= SWITCH_MERGE and time[-1] - t >= SWITCH_MERGE:
            keep.append(t)
            last = t
    return np.array(keep)
