"""Fast mode against reference mode over SPEC 1.5's accuracy envelope.

Random muscles (either shipped fiber-type database, 1 to 3 fiber types,
1..N units per type, L0 0.5-50 cm, L0T 0.01-5 L0, mass 0.1-2000 g, Ur, Lmax)
and random inputs (musculotendon length held, ramped at up to 4 L0/s, or a
sine up to 10 Hz switched on abruptly, always between L0T + 0.6 L0 and
Lpath; activation holds, ramps and steps, or none at all; FES frequencies
0-100 pps), sampled at 1 ms or 0.5 ms. Every example must give
max |fast - reference| <= 1e-3 F0, and the reference mode must succeed.

Two profiles: the default one (derandomized, 20 examples per strategy, up
to 10 units per type, traces of 0.3-0.5 s) and a long one,
``VM_LONG_ACCURACY=1`` (200 examples per strategy, up to 50 units per type,
random: each run draws new examples; a failure prints its case).
Shrinking is off: every try costs a reference run.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass, field

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, assume, given, note, settings, strategies as st

import vm_core
from vm_core import shipped
from vm_core.model import ModelError, build_model
from vm_core.muscles import Muscle, MuscleDatabase, passive_force, tendon_length_at_force

from tests.core.model_fixtures import appendix_e_db

STRATS = ("natural-discrete-bc", "natural-discrete", "natural-continuous", "intramuscular-fes")
TOL = 1e-3          # F0: SPEC 1.5
V_MAX = 4.0         # L0/s: SPEC 1.5's length speed limit

_LONG = bool(os.environ.get("VM_LONG_ACCURACY"))
N_EXAMPLES = 200 if _LONG else 20
MAX_UNITS = 50 if _LONG else 10

_FTDB = {}


def fiber_type_db(name):
    if name not in _FTDB:
        _FTDB[name] = vm_core.load(shipped.path(name))
    return _FTDB[name]


@dataclass
class Case:
    """One muscle and one input trace (everything a failure report needs)."""
    db: str
    types: dict                  # fiber type -> (PCSA fraction, units)
    mass: float                  # g
    L0: float                    # cm
    tendon_ratio: float          # L0T / L0
    lmax: float                  # L0 (Lpath follows)
    Ur: float
    dt: float                    # s, sample interval
    duration: float              # s
    length: dict = field(default_factory=dict)       # kind and parameters (cm, s)
    activation: list = field(default_factory=list)   # [(t start, ramp s, target)], u(0) first
    frequency: list = field(default_factory=list)    # [(t start, ramp s, target pps)]

    @property
    def L0T(self):
        return self.tendon_ratio * self.L0

    @property
    def Lpath(self):
        g = fiber_type_db(self.db).general
        return self.lmax * self.L0 + self.L0T * tendon_length_at_force(passive_force(1.0, 1.0, g), g)

    @property
    def lmt_min(self):
        """The envelope's shortest musculotendon length (cm)."""
        return self.L0T + 0.6 * self.L0


def build(case: Case, strategy: str):
    mdb = MuscleDatabase(fiber_type_db(case.db), [Muscle("M", case.mass, case.L0, case.L0T,
                                                         case.Lpath, case.Ur)])
    mdb.recruitment = strategy
    for ft, (p, nu) in case.types.items():
        mdb.set_fraction_units(0, ft, p, nu)
    return build_model(mdb, "M", recruitment=strategy)


def _builds(case: Case) -> bool:
    try:
        build(case, "natural-discrete")
    except ModelError:
        return False
    return True


def _piecewise(t, start, events):
    """A held value changed by (t start, ramp duration, target) events; a
    ramp of 0 is a step (over one sample)."""
    v = np.full_like(t, start)
    cur = start
    for ts, ramp, target in sorted(events):
        if ramp <= 0.0:
            w = (t >= ts).astype(float)
        else:
            w = np.clip((t - ts) / ramp, 0.0, 1.0)
        v = v + w * (target - cur)
        cur = target
    return v


def inputs(case: Case):
    """time (s), musculotendon length (m), activation, frequency (pps)."""
    n = int(round(case.duration / case.dt)) + 1
    t = np.arange(n) * case.dt
    lp = case.length
    lo, hi = case.lmt_min, case.Lpath
    if lp["kind"] == "sine":
        ph = np.clip(t - lp["t_on"], 0.0, None)
        lmt = lp["center"] + lp["amplitude"] * np.sin(2 * math.pi * lp["hz"] * ph)
    elif lp["kind"] == "ramp":
        w = np.clip((t - lp["t_on"]) * lp["speed"] / abs(lp["end"] - lp["start"]), 0.0, 1.0)
        lmt = lp["start"] + w * (lp["end"] - lp["start"])
    else:
        lmt = np.full(n, lp["center"])
    lmt = np.clip(lmt, lo, hi)
    act = case.activation
    u = _piecewise(t, act[0], act[1:]) if act else np.zeros(n)
    fr = case.frequency
    f = _piecewise(t, fr[0], fr[1:]) if fr else np.zeros(n)
    # (overlapping events can sum below 0, e.g. -27 pps, and steps leave round-off
    # such as -2e-111 pps: the core refuses < 0, clipped like the activation)
    return t, lmt / 100.0, np.clip(u, 0.0, 1.0), np.clip(f, 0.0, None)


SLACK = 1e-4        # F0: the tendon is slack below this force ...
TAUT = 1e-2         # ... and taut again above this one


def slack_impact(force_f0) -> bool:
    """True when the tendon goes slack and is then caught up again: the
    fascicle flies free while the tendon is slack and hits it again, and the
    error the flight collects becomes force at once (the hardest case for the
    fast mode's step control; reported with every failure)."""
    slack = np.flatnonzero(force_f0 < SLACK)
    return slack.size > 0 and bool(np.any(force_f0[slack[0]:] > TAUT))


def run_both(case: Case, strategy: str):
    m = build(case, strategy)
    t, lmt, u, f = inputs(case)
    fr = f if strategy == "intramuscular-fes" else None
    rf = m.simulate(t, lmt, u, fr, mode="fast")
    rr = m.simulate(t, lmt, u, fr, mode="reference")
    assert np.all(np.isfinite(rf.force_f0)) and np.all(rf.force_f0 >= 0.0)
    return t, rf.force_f0, rr.force_f0


def max_error(case: Case, strategy: str):
    """max |fast - reference| (F0) and the time where it occurs."""
    t, fast, ref = run_both(case, strategy)
    err = np.abs(fast - ref)
    k = int(np.argmax(err))
    return float(err[k]), float(t[k])


def _log_uniform(lo, hi):
    """lo..hi evenly in log (hypothesis's simplest value, 0, maps to lo)."""
    return st.floats(0.0, 1.0).map(lambda x: min(hi, lo * (hi / lo) ** x))


@st.composite
def cases(draw, strategy, max_units=MAX_UNITS):
    db = draw(st.sampled_from([shipped.HUMAN, shipped.FELINE]))
    names = [ft.name for ft in fiber_type_db(db).fiber_types]
    chosen = draw(st.lists(st.sampled_from(names), min_size=1, max_size=len(names), unique=True))
    weights = [draw(st.floats(0.05, 1.0)) for _ in chosen]
    total = sum(weights)
    types = {ft: (w / total, draw(st.integers(1, max_units))) for ft, w in zip(chosen, weights)}
    L0 = draw(_log_uniform(0.5, 50.0))
    case = Case(db=db, types=types, mass=draw(_log_uniform(0.1, 2000.0)), L0=L0,
                tendon_ratio=draw(_log_uniform(0.01, 5.0)), lmax=draw(st.floats(1.1, 1.8)),
                Ur=draw(st.floats(0.075, 0.95)), dt=draw(st.sampled_from([1e-3, 5e-4])),
                duration=draw(st.floats(0.3, 0.5)))
    assume(_builds(case))   # "any muscle that builds" (the core's plausible ranges)
    lo, hi = case.lmt_min, case.Lpath
    span = hi - lo
    vmax = V_MAX * L0       # cm/s
    kind = draw(st.sampled_from(["hold", "sine", "ramp"]))
    if kind == "sine":
        hz = draw(st.floats(0.5, 10.0))
        amp_max = min(vmax / (2 * math.pi * hz), 0.5 * span)
        amp = draw(st.floats(0.05, 1.0)) * amp_max
        center = lo + amp + draw(st.floats(0.0, 1.0)) * (span - 2 * amp)
        case.length = dict(kind=kind, center=center, amplitude=amp, hz=hz,
                           t_on=draw(st.floats(0.0, 0.5 * case.duration)))
    elif kind == "ramp":
        a, b = lo + draw(st.floats(0.0, 1.0)) * span, lo + draw(st.floats(0.0, 1.0)) * span
        if abs(b - a) < 1e-3 * span:
            b = lo if a > lo + 0.5 * span else hi
        case.length = dict(kind=kind, start=a, end=b, speed=draw(st.floats(0.05, 1.0)) * vmax,
                           t_on=draw(st.floats(0.0, 0.5 * case.duration)))
    else:
        case.length = dict(kind=kind, center=lo + draw(st.floats(0.0, 1.0)) * span)
    akind = draw(st.sampled_from(["passive", "hold", "changes"]))
    event = st.tuples(st.floats(0.0, 0.8 * case.duration),
                      st.one_of(st.just(0.0), st.floats(0.001, 0.3)), st.floats(0.0, 1.0))
    if akind == "hold":
        case.activation = [draw(st.floats(0.0, 1.0))]
    elif akind == "changes":
        case.activation = [draw(st.sampled_from([0.0, 0.0, 0.5, 1.0]))] + draw(
            st.lists(event, min_size=1, max_size=3))
    if strategy == "intramuscular-fes":
        fevent = st.tuples(st.floats(0.0, 0.8 * case.duration),
                           st.one_of(st.just(0.0), st.floats(0.001, 0.3)), st.floats(0.0, 100.0))
        case.frequency = [draw(st.floats(0.0, 100.0))] + draw(st.lists(fevent, max_size=2))
    return case


_SETTINGS = settings(
    max_examples=N_EXAMPLES, deadline=None, database=None, derandomize=not _LONG,
    phases=[Phase.explicit, Phase.reuse, Phase.generate],   # no shrinking: each try runs
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,   # the reference
                           HealthCheck.filter_too_much])


@pytest.mark.parametrize("strategy", STRATS)
@_SETTINGS
@given(data=st.data())
def test_fast_mode_within_1e3_F0_of_reference(strategy, data):
    case = data.draw(cases(strategy))
    note(repr(case))
    t, fast, ref = run_both(case, strategy)
    err = np.abs(fast - ref)
    k = int(np.argmax(err))
    note(f"max |fast - reference| = {err[k]:.3g} F0 at t = {t[k]:.4g} s; "
         f"slack tendon caught up: {slack_impact(ref)}")
    assert err[k] <= TOL, f"{strategy}: {err[k]:.3g} F0 at t = {t[k]:.4g} s for {case!r}"


# ---- cases found by this search, kept as plain regressions -------------------
def _short_fascicle(strategy):
    """L0 1.1 cm, fascicle near 0.7 L0, units recruited by a ramp: the reference
    mode's BDF failed here ("Required step size is less than spacing between
    numbers") before it was restarted at every recruitment threshold."""
    c = Case(db=shipped.HUMAN, types={"SS": (0.6, 5), "F": (0.4, 5)}, mass=1.0, L0=1.1,
             tendon_ratio=0.5, lmax=1.4, Ur=0.8, dt=1e-3, duration=0.3)
    c.length = dict(kind="hold", center=c.L0T + 0.7 * c.L0)
    c.activation = [0.0, (0.05, 0.1, 1.0)]
    return c


@pytest.mark.parametrize("strategy", STRATS[:3])
def test_reference_mode_succeeds_at_short_fascicle_lengths(strategy):
    err, at = max_error(_short_fascicle(strategy), strategy)
    assert err <= TOL, f"{err:.3g} F0 at t = {at:.4g} s"


def test_fes_frequency_step_within_1e3_F0():
    """66 pps to 0 within one 0.5 ms sample while the muscle is stretched: Af
    follows the frequency unfiltered, so the force collapses within the
    sample (the fast mode was 4.3e-2 F0 off before its steps followed the
    frequency's change)."""
    c = Case(db=shipped.HUMAN, types={"S": (0.665, 10), "F": (0.335, 6)}, mass=0.705, L0=1.0,
             tendon_ratio=1.0, lmax=1.549, Ur=0.523, dt=5e-4, duration=0.3)
    c.length = dict(kind="ramp", start=c.lmt_min, end=c.lmt_min + 0.57, speed=1.69, t_on=0.115)
    c.activation = [1.0]
    c.frequency = [66.4, (0.1583, 0.0, 0.0)]
    err, at = max_error(c, "intramuscular-fes")
    assert err <= TOL, f"{err:.3g} F0 at t = {at:.4g} s"


def test_fes_sag_switch_located_within_a_step():
    """FES, human F (with sag), the frequency ramped from 0 to 60 pps over 30
    ms on a held length: sag's target switches where f / f0.5 crosses 0.1.
    Taken at the start of each unit interval, the switch was first order in
    the step: 9.2e-4 F0 at 1 ms, 1.8e-4 at 0.1 ms; located within the
    interval it converges as the step squared (5.4e-4, 2.6e-5)."""
    c = Case(db=shipped.HUMAN, types={"F": (1.0, 5)}, mass=5.0, L0=5.0, tendon_ratio=0.5,
             lmax=1.3, Ur=0.5, dt=1e-3, duration=0.2)
    c.length = dict(kind="hold", center=1.03 * c.L0T + 0.95 * c.L0)
    c.activation = [1.0]
    c.frequency = [0.0, (0.05, 0.03, 60.0)]
    m = build(c, "intramuscular-fes")
    t, lmt, u, f = inputs(c)
    ref = m.simulate(t, lmt, u, f, mode="reference").force_f0
    err = {h: float(np.max(np.abs(m.copy(hmax=h).simulate(t, lmt, u, f).force_f0 - ref)))
           for h in (1e-3, 1e-4)}
    assert err[1e-3] <= TOL, err
    assert err[1e-4] <= 5e-5, err


def test_reference_mode_succeeds_on_a_tiny_stiff_muscle():
    """L0 1.2 cm, L0T 1 % of L0, 20 units (84 states), active and stretched:
    scipy's BDF crawls through the stiff, barely damped mass-tendon mode (on
    L0 0.5 cm it took 572000 right-hand side calls for 0.32 s); past its
    effort cap the piece is redone with LSODA (dense Jacobian: LSODA takes no
    sparse one), which needs a few ten thousand."""
    c = Case(db=shipped.FELINE, types={"S": (1.0, 20)}, mass=17.96, L0=1.2, tendon_ratio=0.01,
             lmax=1.254, Ur=0.9, dt=1e-3, duration=0.32)
    c.length = dict(kind="ramp", start=c.lmt_min + 0.57 * (c.Lpath - c.lmt_min), end=c.Lpath,
                    speed=1.81, t_on=0.0)
    c.activation = [0.457]
    err, at = max_error(c, "natural-discrete")
    assert err <= TOL, f"{err:.3g} F0 at t = {at:.4g} s"


def test_reference_mode_keeps_bdf_on_a_large_model(monkeypatch):
    """205 states (2 types x 25 units), L0 1.3 cm, activation step at t = 0,
    0.5 ms rows: scipy's BDF needs ~2.9e5 right-hand side calls per simulated
    second here, over the small-model cap of 1e5; LSODA, the small models'
    fallback, factors a dense Jacobian (O(n^3): a 68-unit muscle of the long
    profile took over 20 min that way, BDF 10 s). From 200 states on BDF
    keeps the piece (model.REFERENCE_CHAIN): no LSODA piece, same accuracy."""
    import scipy.integrate
    used = []
    solve_ivp = scipy.integrate.solve_ivp

    def spy(fun, t_span, y0, method="RK45", **kw):
        used.append(method)
        return solve_ivp(fun, t_span, y0, method=method, **kw)
    monkeypatch.setattr(scipy.integrate, "solve_ivp", spy)
    c = Case(db=shipped.FELINE, types={"F": (0.64, 25), "S": (0.36, 25)}, mass=0.992, L0=1.325,
             tendon_ratio=0.458, lmax=1.441, Ur=0.212, dt=5e-4, duration=0.15)
    c.length = dict(kind="sine", center=1.632, amplitude=0.0118, hz=8.0, t_on=0.0)
    c.activation = [0.0, (1e-6, 0.0, 0.447)]
    err, at = max_error(c, "natural-discrete")
    assert set(used) == {"BDF"}, used
    assert err <= TOL, f"{err:.3g} F0 at t = {at:.4g} s"


def test_reference_mode_succeeds_on_pieces_of_a_few_microseconds():
    """Found by bench/accuracy_survey.py: the activation steps 0.016 -> 0.88
    within one 0.5 ms row, crossing 14 thresholds, so the pieces between
    restarts are a few us long (fascicle held near 1.74 L0). BDF, LSODA and
    Radau all failed a 4 us piece from their first step of 1 us ("Required
    step size is less than spacing between numbers"); the chain is retried
    with a first step of 1 ns (model.FIRST_STEP_RETRY)."""
    c = Case(db=shipped.HUMAN, types={"S": (0.3078720997680403, 14), "F": (0.6921279002319597, 5)},
             mass=13.343144889628858, L0=0.9310024349348772, tendon_ratio=0.03398621000039517,
             lmax=1.7732001604217529, Ur=0.3798898438674017, dt=0.0005, duration=0.46,
             length={"kind": "hold", "center": 1.6489233908475405},
             activation=[0.0, (0.1477890078175564, 0.18294549063395435, 0.04766642019764135),
                         (0.207815398698421, 0.0, 0.9152911293613044), (0.017, 0.01, 1e-05)])
    err, at = max_error(c, "natural-discrete")
    assert err <= TOL, f"{err:.3g} F0 at t = {at:.4g} s"


# ---- slack tendons caught up again (impacts), kept as plain regressions ------

def _impact_nc():
    """Natural Continuous, L0 50 cm, L0T 1 % of L0: the fascicle flies free
    for tens of ms between impacts on the tendon (spikes of up to 3.5 F0 within
    one sample). The fast mode missed the spikes by 3.0e-2 F0 while its (L, V)
    error estimate saw only length errors, at the tolerance of a taut tendon."""
    return Case(db=shipped.HUMAN, types={"F": (1.0, 10)}, mass=17.409051508778134, L0=50.0,
                tendon_ratio=0.01, lmax=1.5935136295737629, Ur=0.45926264501826275, dt=0.001,
                duration=0.46537772784289355,
                length={"kind": "sine", "center": 38.36458685946386,
                        "amplitude": 7.864586859463865, "hz": 4.047341694775663, "t_on": 0.0},
                activation=[0.4292712716469961], frequency=[])


def _impact_yield():
    """Brown & Cheng, human SS (with yield) and F, L0T 1 % of L0, a sine from
    0.057 s under a held activation: the velocity jumps at every impact, and
    yield (which follows |V|) advanced with the velocity frozen over a step
    was 3.95e-3 F0 off at the next impact."""
    return Case(db=shipped.HUMAN, types={"SS": (0.8285886166630146, 4), "F": (0.17141138333698525, 2)},
                mass=47.51720669670544, L0=14.270939471428226, tendon_ratio=0.010003793815232935,
                lmax=1.1906210371057635, Ur=0.9329044672687911, dt=0.001,
                duration=0.31059237306745824,
                length={"kind": "sine", "center": 10.301499801579734,
                        "amplitude": 1.4712983446115222, "hz": 6.174866857849004,
                        "t_on": 0.057128283208143976},
                activation=[0.729293959919996], frequency=[])


def _fresh_step():
    """Natural Discrete, mass 0.1 g on a 43 cm fascicle, activation stepped to
    0.86 within the first sample: a fresh state's first step advances the
    unit filters with (L, V) frozen at its start (first order); one 1 ms step
    there left the light fascicle 1.3e-3 F0 off when the tendon was caught
    up, 20 ms later."""
    c = Case(db=shipped.HUMAN, types={"S": (1.0, 10)}, mass=0.1, L0=43.0642201775568,
             tendon_ratio=0.01, lmax=1.7951066402989593, Ur=0.30245546279075186, dt=1e-3,
             duration=0.2)
    c.length = dict(kind="hold", center=45.9397126728922)
    c.activation = [0.0, (5.960464477539063e-08, 0.0, 0.8647734611818096)]
    return c


@pytest.mark.parametrize("make, strategy", [(_impact_nc, "natural-continuous"),
                                            (_impact_yield, "natural-discrete-bc"),
                                            (_fresh_step, "natural-discrete")])
def test_slack_tendon_impacts_within_1e3_F0(make, strategy):
    t, fast, ref = run_both(make(), strategy)
    assert slack_impact(ref)
    err = np.abs(fast - ref)
    assert float(np.max(err)) <= TOL, f"{np.max(err):.3g} F0 at t = {t[np.argmax(err)]:.4g} s"


# ---- found by the long survey (bench/accuracy_survey.py) ---------------------

def _long_flight_bc():
    """Brown & Cheng, 74 units, a 1.4 g fascicle of 17 cm, L0T 1 % of L0,
    shortened at 3.7 L0/s from 7 ms under a held activation: the fascicle
    flies free for 120 ms, accelerating, and hits the tendon at 0.127 s. Each
    unit's Af follows its effective length (Brown & Cheng), which moves fast
    in a flight; the force coefficients' rate left that out, a first-order
    error: 2.5e-6 L0 off at the impact, 5.4e-3 F0."""
    return Case(db=shipped.HUMAN, types={"F": (0.43636735379378655, 44), "S": (0.2311105151327963, 4),
                                         "SS": (0.3325221310734172, 26)},
                mass=1.3792194715580388, L0=17.197909771130437, tendon_ratio=0.01,
                lmax=1.4650410096007531, Ur=0.5032077662250812, dt=0.001, duration=0.135,
                length={"kind": "ramp", "start": 20.341282495145073, "end": 13.20005736766451,
                        "speed": 64.31960848947143, "t_on": 0.0069101678834307964},
                activation=[0.8389741524877541], frequency=[])


def _activation_step_in_flight():
    """Brown & Cheng, feline SS, L0 25 cm: the activation steps 1 -> 0.08
    within one 0.5 ms row while the fascicle flies free on a slack tendon.
    The units' force changes at once, and 1 ms steps over it set the fascicle
    flying 2.4e-4 L0/s too fast for 60 ms: 1.07e-2 F0 at the impact. (A
    step of the activation now opens a refinement window as a velocity jump
    does.)"""
    return Case(db=shipped.FELINE, types={"SS": (1.0, 4)}, mass=943.4655746460603,
                L0=25.366837489822867, tendon_ratio=0.034657242157757326,
                lmax=1.792735081576367, Ur=0.40099826432549474, dt=0.0005, duration=0.5,
                length={"kind": "sine", "center": 20.09247115106094,
                        "amplitude": 2.183678617810556, "hz": 5.923760271985397,
                        "t_on": 0.08932089462188682},
                activation=[1.0, (0.1712812636142258, 0.0, 0.08210431740661474)], frequency=[])


def _fes_frequency_step_in_flight():
    """FES, L0 50 cm, L0T 1 % of L0: the frequency steps 0.33 -> 80 pps within
    one 0.5 ms row while the fascicle flies free. Af follows the frequency
    unfiltered and far from linearly; steps over which f / f0.5 changed by
    0.25 (and a force rate without df/dt) set it flying 5e-5 L0/s too fast:
    2.8e-3 F0 at the impact."""
    return Case(db=shipped.FELINE, types={"S": (0.35469109845102387, 4), "F": (0.6453089015489761, 4)},
                mass=249.92729948459203, L0=50.0, tendon_ratio=0.01, lmax=1.5354568119327392,
                Ur=0.21203098360645128, dt=0.0005, duration=0.33067401179426426,
                length={"kind": "ramp", "start": 68.58338828073006, "end": 69.97906456684012,
                        "speed": 100.0, "t_on": 0.00047},
                activation=[0.0, (0.1729710109505112, 0.2114542527071894, 0.15),
                            (0.13053542317969338, 0.05394521669812913, 4.530006372647462e-67),
                            (5e-324, 0.20034754012671774, 0.6053100152061345)],
                frequency=[0.3333333333333333, (0.2535269467148221, 0.0, 19.711585529622695),
                           (0.11638319692579446, 0.0, 80.34596431789313)])


def _fes_activation_and_frequency_drop():
    """FES, three fiber types, L0T 3 % of L0, held length: activation 0.83 ->
    0.09 and frequency 37 -> 0.09 pps within the same 1 ms row. The CE force
    falls by nine tenths within the row and the fascicle rings on the tendon:
    2.8e-3 F0 one sample later."""
    return Case(db=shipped.HUMAN, types={"F": (0.44082064848506414, 4), "S": (0.2476007747156769, 3),
                                         "SS": (0.3115785767992589, 4)},
                mass=22.316323392851114, L0=11.366303688704834, tendon_ratio=0.031477822774926015,
                lmax=1.37032540602112, Ur=0.20250700832710694, dt=0.001, duration=0.3,
                length={"kind": "hold", "center": 14.738175771821842},
                activation=[0.0, (0.19468388802313813, 0.0, 0.08746309823638422),
                            (5e-324, 0.0, 0.8535432483795531), (0.09874339802350494, 0.0, 0.8322900706779508)],
                frequency=[36.56457212299863, (0.19468388802313813, 0.0, 0.08746309823638422),
                           (5e-324, 0.0, 0.8535432483795531)])


def _fes_frequency_switched_on():
    """FES, feline S, the fascicle held near 1.6 L0 (nf at its floor there, so
    Af is a step of the frequency at f = 0+), the frequency ramped up from 0
    pps: the force doubles within the row where f leaves 0, and the fascicle
    rang on the stiff tendon 1.06e-3 F0 off at the end of it. (A frequency
    switched on or off now opens a refinement window.)"""
    return Case(db=shipped.FELINE, types={"S": (1.0, 5)}, mass=7.806443091778043,
                L0=2.6981934036398396, tendon_ratio=0.01, lmax=1.6, Ur=0.28, dt=0.001,
                duration=0.25, length={"kind": "hold", "center": 4.342900877338684},
                activation=[0.9999999999999999],
                frequency=[71.72147948720237, (0.1596470133027774, 0.0, 1.175494351e-38),
                           (0.21289600591690422, 0.29999999999999993, 47.842699842363544)])


def _passive_bounce():
    """Brown & Cheng, 71 units at rest, a 0.1 g fascicle of 44 cm on a tendon
    of 1 % of L0, stretched at 2.9 L0/s: the fascicle bounces on the tendon.
    Here the reference mode was the one off: at rtol 1e-9 it was 2.1e-3 F0
    from the fast mode, which agrees with a reference at rtol 1e-11 to 1.2e-4
    (BDF's error norm is a mean over all 289 states, so the fascicle's share
    of it shrinks as the model grows); the reference now runs at 1e-10."""
    return Case(db=shipped.HUMAN, types={"F": (0.6428571428571429, 26), "SS": (0.35714285714285715, 45)},
                mass=0.1, L0=44.00079981709343, tendon_ratio=0.01, lmax=1.5363823919990567,
                Ur=0.4518783344029312, dt=0.001, duration=0.4687988350604667,
                length={"kind": "ramp", "start": 46.3488875063056, "end": 68.02308776461133,
                        "speed": 125.63996504276724, "t_on": 0.1919914265283534},
                activation=[5e-324], frequency=[])


def _heavy_coast_between_bounces():
    """Natural Discrete, 8 F units, a 1.3 kg fascicle of 41 cm on a tendon of
    1 % of L0, activation held then ramped down: the fascicle coasts for up
    to 0.1 s on the slack tendon between bounces. The units' force error of
    each step in the flight (the coefficients taken linear over a step while
    they rise) travels with the fascicle as a velocity error and lands on the
    full stiffness at the next bounce: 3.7e-3 F0 there. (The unit-side
    estimate is now weighted for a flight's length in a free flight.)"""
    return Case(db=shipped.HUMAN, types={"F": (1.0, 8)}, mass=1328.1738365157034,
                L0=41.45682952786759, tendon_ratio=0.01, lmax=1.796638964352545,
                Ur=0.7213674979565232, dt=0.001, duration=0.4262510183955758,
                length={"kind": "sine", "center": 26.52242892062631, "amplitude": 1.230886370081418,
                        "hz": 5.554395531246422, "t_on": 0.02716723099352152},
                activation=[0.5, (0.10257622933374953, 0.08155878298427179, 0.28594280685051215),
                            (0.02325674928537432, 0.19834052225060372, 9.109028102020445e-183),
                            (0.031174515954926228, 0.22120524317510773, 0.46867178375646323)],
                frequency=[])


def _recruitment_sweep_within_a_row():
    """Brown & Cheng, 21 units, a 216 g fascicle on a slack tendon: U steps
    0 -> 0.79 within one 0.5 ms row, recruiting every unit within it. Taken
    in four steps (the activation-slope window), the units' filters were left
    1.7e-3 F0 off at the impact 27 ms later. (Each step now changes U by at
    most 0.05.)"""
    return Case(db=shipped.FELINE, types={"SS": (0.047619047619047616, 1), "F": (0.9523809523809523, 20)},
                mass=215.8806291811759, L0=7.613115270317856, tendon_ratio=0.021675790862574842,
                lmax=1.1, Ur=0.7207735894220848, dt=0.0005, duration=0.25,
                length={"kind": "sine", "center": 6.977834007784583, "amplitude": 0.3910565076520609,
                        "hz": 9.152546117510562, "t_on": 5e-324},
                activation=[0.0, (0.18766373191039687, 0.0, 0.7853222605868717)], frequency=[])


def _fes_frequency_jump_launches_flight():
    """FES, 5 feline F units, a 0.1 g fascicle on a slack tendon: the frequency
    jumps 0.28 -> 45 pps within one row and the fascicle shoots off at 11 L0/s
    into an impact 3 ms later. The unit-side estimate asked for a step 30 times
    finer within that row, but a window only reaches the next rows: 1.5e-3
    F0 at the impact. (The rest of the row is now re-planned at the step the
    estimate asks for.)"""
    return Case(db=shipped.FELINE, types={"F": (1.0, 5)}, mass=0.1, L0=3.3726707680213717,
                tendon_ratio=0.017434062766380046, lmax=1.17, Ur=0.6932343684538199, dt=0.001,
                duration=0.1, length={"kind": "sine", "center": 2.464016747030427,
                                      "amplitude": 0.16068685136878985, "hz": 8.903015728412,
                                      "t_on": 6.103515625e-05},
                activation=[0.06414417468552404],
                frequency=[0.28, (0.04343566711565115, 0.0, 44.91258680217746)])


def _passive_coast_force_floor():
    """Natural Discrete at rest, a 36 g fascicle of 50 cm stretched by a sine
    on a tendon of 1.1 % of L0: the fascicle coasts on the slack tendon and its
    passive force (PE1's pull against the viscous term) reaches its floor 0
    early in a step. Both stages were past it, their accelerations equal, the
    velocity estimate 0, and the step missed the force before the kink: a
    velocity error of 6.6e-6 L0/s, 1.5e-3 F0 at the impact 0.13 s later. (The
    estimate now also compares the first stage with the step's start.)"""
    return Case(db=shipped.HUMAN, types={"F": (0.22527799348827968, 1), "S": (0.6320751729355454, 1),
                                         "SS": (0.14264683357617494, 1)},
                mass=36.05650237100573, L0=50.0, tendon_ratio=0.011350613148108002,
                lmax=1.1370242532485102, Ur=0.19076852677963663, dt=0.001,
                duration=0.4684450733813477,
                length={"kind": "sine", "center": 48.748058357754715, "amplitude": 6.715480277218245,
                        "hz": 4.028928079774046, "t_on": 0.16740860014569323},
                activation=[], frequency=[])


def _fling_after_a_slack_rest():
    """Brown & Cheng, an 11 g fascicle of 50 cm held at 0.6 L0 by its own
    compressed passive force (the tendon of 1 % of L0 slack) while its units
    rise at U 0.33, then jerked by a ramp at 2.3 L0/s: the taut tendon flings
    it off at 3.5 L0/s and it lands 40 ms later. The fling returns a length
    error from before it as a velocity error of the flight: 1.4e-8 L0 at the
    jerk, 1.5e-3 F0 at the landing (the fifth survey, seed 68000). The
    unit-side estimate in a free flight is now weighted VM_FLING_W = 10 times
    more, and takes Fpe2 and FL FV by their magnitudes (here they cancel)."""
    return Case(db=shipped.HUMAN, types={"S": (0.090891786887665, 31), "F": (0.4544070728987999, 8),
                                         "SS": (0.45470114021353514, 6)},
                mass=11.343811821129854, L0=50.0, tendon_ratio=0.01, lmax=1.4682555615766415,
                Ur=0.43942767775470826, dt=0.001, duration=0.31202838055783166,
                length={"kind": "ramp", "start": 30.5, "end": 67.60749233507724,
                        "speed": 115.90568687319018, "t_on": 0.1104278756381204},
                activation=[0.3333333333333333], frequency=[])


def _jerk_after_a_slack_rest():
    """Natural Continuous, a 0.1 g fascicle of 50 cm held short on a slack
    tendon of 1 % of L0 under activation ramps, then jerked by a ramp at 3.7
    L0/s: flung off the tendon, it lands again 0.19 s later. A length error
    of 8e-9 L0 before the jerk was 1.8e-3 F0 at the landing (the sixth
    survey, seed 71000, four variants; also on 2301cbb); the (L, V) solve is
    now held to VM_LV_TOL_FLIGHT in a flight regime."""
    return Case(db=shipped.HUMAN, types={"F": (0.261569931383572, 9), "S": (0.05216414447026234, 22),
                                         "SS": (0.6862659241461658, 40)},
                mass=0.1, L0=50.0, tendon_ratio=0.01, lmax=1.5, Ur=0.6225366282777711, dt=0.0005,
                duration=0.4090711062238486,
                length={"kind": "ramp", "start": 30.5, "end": 64.18724661559925,
                        "speed": 183.9853606589324, "t_on": 0.17421026341529192},
                activation=[0.5, (0.3032680240706806, 0.184824119626163, 0.27703731398983417),
                            (5.960464477539063e-08, 0.184824119626163, 0.7646357100225516),
                            (0.04757160302707497, 0.2244895149452967, 0.3816207237909889)],
                frequency=[])


def _step_down_of_activation(level=0.27887544903458666):
    """Natural Discrete, a 24 g fascicle of 30 cm on a taut tendon of 1 % of
    L0: U steps down 0.87 -> 0.28 within one 0.5 ms row, and 51 ms later a
    ramp at 3.7 L0/s flings the fascicle off the tendon. The units' force
    error in the 2.5 ms after the step (7e-7 F0, far below any tolerance)
    came back as 1.9e-3 F0 at the landing (the sixth survey, seed 71000; also
    on 2301cbb). The step's row and the next 1 ms are now taken at hmax / 32
    (VM_IMPACT_F): 8.1e-4; with the ringing regime too, 3.0e-5."""
    return Case(db=shipped.HUMAN, types={"F": (0.46802034845185686, 1), "SS": (0.30378618277767183, 39),
                                         "S": (0.2281934687704712, 27)},
                mass=24.22001775922718, L0=29.757242766385815, tendon_ratio=0.01,
                lmax=1.2588234390943476, Ur=0.4232938363422769, dt=0.0005,
                duration=0.4470403643000578,
                length={"kind": "ramp", "start": 20.78281970347705, "end": 23.637660421931656,
                        "speed": 109.86645459872729, "t_on": 0.22065468568303137},
                activation=[1.0, (0.16941230101597676, 0.0, level),
                            (0.017, 0.0, 0.8679983031668115)],
                frequency=[])


def test_a_step_of_activation_is_refined_and_a_noisy_one_is_not():
    """The step-of-U refinement (the impact refinement's time left, plan[9];
    vm_kernel.h) opens on a step of U after a hold and runs for its row and
    the next 1 ms, its time left ending half a row from 0; a noisy U whose
    every row changes about as much as the last does not open it (it would
    refine every row)."""
    c = _step_down_of_activation()
    m = build(c, "natural-discrete")
    dt = 5e-4
    t = np.arange(21) * dt
    lmt = np.full_like(t, c.length["start"])

    def run(u, state=None):
        m.simulate(t[:len(u)], lmt[:len(u)], np.asarray(u, dtype=float), mode="fast", state=state)
        return m.get_state()

    hold = run([0.8] * 20)
    assert hold["plan"][9] <= 0.0
    stepped = run([0.8, 0.3], state=hold)
    assert stepped["plan"][9] == pytest.approx(1e-3 - 0.5 * dt)
    left = run([0.3, 0.3], state=stepped)
    assert left["plan"][9] == pytest.approx(5e-4 - 0.5 * dt)
    assert run([0.3, 0.3], state=left)["plan"][9] <= 0.0
    # the first row of the noise is a step after the hold; the others are not
    noisy = run([0.8 if k % 2 else 0.6 for k in range(21)], state=hold)
    assert noisy["plan"][9] <= 0.0


def test_rattle_after_a_fling():
    """_step_down_of_activation with U stepped down to 0: the relaxed
    fascicle, flung off the tendon, rattles on it (about ten impacts of
    under 0.5 ms each, up to 1 F0, within 60 ms) and each impact amplifies
    the state error it meets: 6e-7 F0 and 8e-10 L0 before the ramp became
    3.1e-3 F0, and finer steps alone did not bring it down steadily (1.0e-3
    at hmax / 4, 1.5e-3 at hmax / 16). The ringing regime (a Q factor above
    VM_RING_Q = 3, in motion) now holds the velocity estimate 30 times
    tighter and takes steps 6 times shorter: 2.8e-4."""
    t, fast, ref = run_both(_step_down_of_activation(level=0.0), "natural-discrete")
    assert slack_impact(ref)
    err = np.abs(fast - ref)
    assert float(np.max(err)) <= 0.5 * TOL, f"{np.max(err):.3g} F0 at t = {t[np.argmax(err)]:.4g} s"


def test_the_ringing_regime_opens_only_on_a_barely_damped_fascicle_in_motion():
    """The ringing regime's time left (plan[13]; vm_kernel.h): the relaxed
    fascicle on the stiff tendon of _step_down_of_activation, rattling after
    the fling, is in it; the same muscle held still and relaxed at 1.1 L0
    is not (its Q is as high, but nothing moves), nor is the Appendix E
    muscle (Q below 1: well damped) under the bench's activation, so the
    regime costs those nothing."""
    c = _step_down_of_activation(level=0.0)
    m = build(c, "natural-discrete")
    t, lmt, u, _ = inputs(c)

    def regime(model, t, lmt, u, f=None):
        model.reset(lmt[0], u[0], 0.0 if f is None else f[0])
        left = []
        for k in range(1, len(t)):
            model.step(t[k] - t[k - 1], lmt[k], u[k], 0.0 if f is None else f[k])
            left.append(model.get_state()["plan"][13])
        return np.array(left)

    flung = regime(m, t, lmt, u)
    assert np.all(flung[t[1:] > c.length["t_on"]] > 0.0)
    # relaxed at 1.1 L0, the tendon taut under the passive force: barely damped, but still
    held_at = (1.1 + c.tendon_ratio) * c.L0 / 100.0
    held = regime(m, t, np.full_like(lmt, held_at), np.zeros_like(u))
    assert np.all(held == 0.0)
    tb = np.arange(0.0, 1.0 + 1e-9, 1e-3)
    ub = 0.5 - 0.5 * np.cos(2 * np.pi * 2 * tb)
    bench = build_model(appendix_e_db(30), "AppE", recruitment="natural-discrete")
    assert np.all(regime(bench, tb, np.full_like(tb, 0.16), ub) == 0.0)


def test_ringing_before_a_lift_off_within_half_the_limit():
    """Brown & Cheng at rest, an 8 g fascicle of 27 cm stretched at 4 L0/s:
    it rings for 0.2 s on a tendon of 1.6 % of L0 held near its slack length,
    then flies 24 ms when the stretch stops and lands on the tendon again.
    The ringing's phase error at the lift-off becomes the flight's: 9.7e-4 F0
    at the impact, the survey case with the least margin, while the (L, V)
    tolerance ignored that a tendon near its slack length is one the fascicle
    may leave (it now shrinks with the tendon's stiffness fraction)."""
    c = Case(db=shipped.FELINE, types={"SS": (0.19453280801811654, 1), "F": (0.5180975424301876, 1),
                                       "S": (0.28736964955169575, 1)},
             mass=8.250308150586237, L0=26.908019193797347, tendon_ratio=0.01593759367224725,
             lmax=1.6, Ur=0.7803967005093226, dt=0.0005, duration=0.33106986534174854,
             length={"kind": "ramp", "start": 16.575301799140544, "end": 43.4631866822569,
                     "speed": 107.63100045442164, "t_on": 0.05455328278637831},
             activation=[], frequency=[])
    t, fast, ref = run_both(c, "natural-discrete-bc")
    assert slack_impact(ref)
    err = np.abs(fast - ref)
    assert float(np.max(err)) <= 0.5 * TOL, f"{np.max(err):.3g} F0 at t = {t[np.argmax(err)]:.4g} s"


@pytest.mark.parametrize("make, strategy, impact", [
    (_heavy_coast_between_bounces, "natural-discrete", True),
    (_recruitment_sweep_within_a_row, "natural-discrete-bc", True),
    (_fes_frequency_jump_launches_flight, "intramuscular-fes", True),
    (_passive_coast_force_floor, "natural-discrete", True),
    (_long_flight_bc, "natural-discrete-bc", True),
    (_activation_step_in_flight, "natural-discrete-bc", True),
    (_fes_frequency_step_in_flight, "intramuscular-fes", True),
    (_fes_activation_and_frequency_drop, "intramuscular-fes", False),
    (_fes_frequency_switched_on, "intramuscular-fes", False),
    (_passive_bounce, "natural-discrete-bc", True),
    (_fling_after_a_slack_rest, "natural-discrete-bc", True),
    (_jerk_after_a_slack_rest, "natural-continuous", True),
    (_step_down_of_activation, "natural-discrete", True)])
def test_survey_cases_within_1e3_F0(make, strategy, impact):
    t, fast, ref = run_both(make(), strategy)
    assert slack_impact(ref) == impact
    err = np.abs(fast - ref)
    assert float(np.max(err)) <= TOL, f"{np.max(err):.3g} F0 at t = {t[np.argmax(err)]:.4g} s"
