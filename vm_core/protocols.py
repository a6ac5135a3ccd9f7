"""Test responses of a muscle model, ready to plot.

Each protocol builds an input trace (musculotendon length in m, activation,
stimulus frequency in pps), runs the model on it and returns a
:class:`ProtocolResult` with the time series (or, for sweeps, the swept
variable and the steady forces).  The apps' previews and
``virtual-muscle plot`` use these.

The reference length of the isometric protocols is the musculotendon length
at which the fascicle sits at L0 with the tendon stretched only by the
passive force there (:func:`optimal_length`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np

from .muscles import passive_force, tendon_length_at_force

#: protocol key -> label
PROTOCOLS = {
    "twitch": "Twitch",
    "tetanus": "Tetanus",
    "activation-ramp": "Isometric activation ramp",
    "sine-activation": "Sinusoidal activation",
    "stretch": "Isovelocity stretch",
    "shortening": "Isovelocity shortening",
    "force-length": "Force-length sweep",
    "force-velocity": "Force-velocity sweep",
}


@dataclass
class ProtocolResult:
    """Output of one protocol.

    Attributes
    ----------
    protocol : str
        Key of :data:`PROTOCOLS`.
    time : ndarray, s
    length : ndarray, m (musculotendon)
    activation, frequency : ndarray (frequency in pps)
    force : ndarray, N
    force_f0 : ndarray, F0
    fascicle_length : ndarray, L0
    fascicle_velocity : ndarray, L0/s
    x, y : ndarray or None
        For sweeps: the swept variable (fascicle length in L0, or fascicle
        velocity in L0/s) and the steady active + passive force in F0.
    x_label, y_label : str
    passive : ndarray or None
        For the force-length sweep: the passive force in F0 at each x.
    warnings : list of str
    """

    protocol: str
    time: np.ndarray
    length: np.ndarray
    activation: np.ndarray
    frequency: np.ndarray
    force: np.ndarray
    force_f0: np.ndarray
    fascicle_length: np.ndarray
    fascicle_velocity: np.ndarray
    x: np.ndarray | None = None
    y: np.ndarray | None = None
    passive: np.ndarray | None = None
    x_label: str = "time (s)"
    y_label: str = "force (N)"
    warnings: list = field(default_factory=list)

    @property
    def label(self) -> str:
        return PROTOCOLS.get(self.protocol, self.protocol)

    @property
    def is_sweep(self) -> bool:
        return self.x is not None

    def peak_force(self) -> float:
        return float(np.max(self.force)) if len(self.force) else 0.0


# -- model geometry --------------------------------------------------------------

def _geometry(model):
    """(L0 cm, L0T cm, general dict) of a model built by vm_core.build_model."""
    spec = model.spec
    m, g = spec.muscle, spec.general
    return float(m["L0"]), float(m["L0T"]), g


def optimal_length(model, fascicle_length: float = 1.0) -> float:
    """Musculotendon length (m) putting the fascicle at *fascicle_length* L0
    with the tendon stretched by the passive force there."""
    L0, L0T, g = _geometry(model)
    general = SimpleNamespace(**g)
    p = max(passive_force(fascicle_length, model.lmax, general), 1e-12)
    return (L0 * fascicle_length + L0T * tendon_length_at_force(p, general)) / 100.0


class AdvisedModel:
    """A model whose inputs first pass through the manual's input advice
    (:mod:`vm_core.preprocess`): the length low-passed at *smooth_hz* (a
    length held constant is left as it is), the activation raised to
    *exponent*.  Everything else is the wrapped model's.

    Parameters
    ----------
    model : Model
    smooth_hz : float or None, Hz
    exponent : float or None, 0 < X <= 1
    """

    def __init__(self, model, smooth_hz=None, exponent=None):
        self.model, self.smooth_hz, self.exponent = model, smooth_hz, exponent

    def __getattr__(self, name):
        return getattr(self.model, name)

    def inputs(self, time, length, activation):
        """(length, activation) as the simulator gets them."""
        from .preprocess import activation_power, smooth_length
        length = np.asarray(length, float)
        if self.smooth_hz is not None and np.ptp(length) > 0:
            length = smooth_length(time, length, self.smooth_hz)
        if self.exponent is not None:
            activation = activation_power(activation, self.exponent)
        return length, activation

    def simulate(self, time, length, activation, frequency=None):
        length, activation = self.inputs(time, length, activation)
        return self.model.simulate(time, length, activation, frequency)


def _run(model, name, t, length, activation, frequency=None) -> ProtocolResult:
    if frequency is None:
        frequency = np.zeros_like(t)
    if isinstance(model, AdvisedModel):      # the result shows the inputs the simulator got
        length, activation = model.inputs(t, length, activation)
        model = model.model
    r = model.simulate(t, length, activation, frequency if model.needs_frequency else None)
    warnings = list(getattr(r, "warnings", []) or [])
    return ProtocolResult(name, np.asarray(r.time), np.asarray(length), np.asarray(r.activation),
                          np.asarray(frequency), np.asarray(r.force), np.asarray(r.force_f0),
                          np.asarray(r.fascicle_length), np.asarray(r.fascicle_velocity),
                          warnings=warnings)


def _time(duration: float, dt: float) -> np.ndarray:
    n = int(round(duration / dt)) + 1
    return np.linspace(0.0, duration, n)


def _smooth_step(t, t0, t1):
    """0 before t0, 1 after t1, a linear ramp between."""
    if t1 <= t0:
        return (t >= t0).astype(float)
    return np.clip((t - t0) / (t1 - t0), 0.0, 1.0)


# -- time-series protocols ---------------------------------------------------------

def twitch(model, length=None, pulse: float = 0.02, start: float = 0.05, duration: float = 0.5,
           frequency: float = 50.0, dt: float = 1e-3) -> ProtocolResult:
    """Isometric twitch: a brief full-activation pulse of *pulse* s (default
    20 ms; FES: one *pulse* at *frequency* pps).  The model is rate-coded, so
    a "twitch" is the response to this short burst.

    Parameters
    ----------
    length : float, m, optional
        Musculotendon length (default :func:`optimal_length`).
    pulse, start, duration, dt : float, s
    """
    t = _time(duration, dt)
    lm = optimal_length(model) if length is None else float(length)
    u = ((t >= start) & (t < start + pulse)).astype(float)
    f = np.full_like(t, float(frequency))
    return _run(model, "twitch", t, np.full_like(t, lm), u, f)


def tetanus(model, frequency: float | None = None, activation: float = 1.0, length=None,
            on: float = 0.1, off: float | None = None, duration: float = 0.9,
            dt: float = 1e-3) -> ProtocolResult:
    """Isometric tetanus from *on* to *off* s (default: 0.3 s before the end
    of *duration*, so 0.6 s at the default 0.9 s; at least 50 ms on).

    For Intramuscular FES the stimulus runs at *frequency* pps (default 40)
    with *activation* of the PCSA recruited; the natural strategies take
    *activation* (their firing rate follows from it).
    """
    if off is None:
        off = max(on + 0.05, duration - 0.3)
    t = _time(duration, dt)
    lm = optimal_length(model) if length is None else float(length)
    gate = ((t >= on) & (t < off)).astype(float)
    f = np.full_like(t, 40.0 if frequency is None else float(frequency))
    return _run(model, "tetanus", t, np.full_like(t, lm), gate * float(activation), f)


def activation_ramp(model, peak: float = 1.0, length=None, start: float = 0.1, rise: float = 1.0,
                    hold: float = 0.3, fall: float = 0.2, frequency: float = 40.0, dt: float = 1e-3) -> ProtocolResult:
    """Isometric ramp of activation 0 -> *peak* over *rise* s, hold, ramp back down."""
    duration = start + rise + hold + fall + 0.2
    t = _time(duration, dt)
    lm = optimal_length(model) if length is None else float(length)
    up = _smooth_step(t, start, start + rise)
    down = 1 - _smooth_step(t, start + rise + hold, start + rise + hold + fall)
    u = float(peak) * np.minimum(up, down)
    return _run(model, "activation-ramp", t, np.full_like(t, lm), u, np.full_like(t, float(frequency)))


def sine_activation(model, hz: float = 2.0, mean: float = 0.5, amplitude: float = 0.5, length=None,
                    duration: float = 2.0, frequency: float = 40.0, dt: float = 1e-3) -> ProtocolResult:
    """Isometric sinusoidal activation mean - amplitude cos(2 pi hz t), clipped to [0, 1]."""
    t = _time(duration, dt)
    lm = optimal_length(model) if length is None else float(length)
    u = np.clip(mean - amplitude * np.cos(2 * np.pi * hz * t), 0.0, 1.0)
    return _run(model, "sine-activation", t, np.full_like(t, lm), u, np.full_like(t, float(frequency)))


def length_ramp(model, velocity: float = 1.0, activation: float = 1.0, start_length: float | None = None,
                excursion: float = 0.3, settle: float = 0.4, frequency: float = 40.0,
                dt: float = 1e-3) -> ProtocolResult:
    """Isovelocity ramp of the musculotendon length at *velocity* L0/s
    (positive = stretch, negative = shortening) over *excursion* L0, after
    *settle* s of isometric activation.

    The path starts where the fascicle would be at 1 - excursion/2 (stretch)
    or 1 + excursion/2 (shortening) L0, so that the ramp passes through L0.
    """
    if velocity == 0:
        raise ValueError("velocity must not be 0 L0/s")
    L0, _L0T, _g = _geometry(model)
    sign = 1.0 if velocity > 0 else -1.0
    l_start = (1.0 - sign * excursion / 2) if start_length is None else float(start_length)
    lm0 = optimal_length(model, l_start)
    ramp_time = excursion / abs(velocity)
    duration = settle + ramp_time + 0.2
    t = _time(duration, min(dt, ramp_time / 50))
    travel = np.clip(t - settle, 0.0, ramp_time) * velocity * L0 / 100.0
    u = _smooth_step(t, 0.0, 0.05) * float(activation)
    name = "stretch" if velocity > 0 else "shortening"
    return _run(model, name, t, lm0 + travel, u, np.full_like(t, float(frequency)))


def stretch(model, velocity: float = 1.0, **kw) -> ProtocolResult:
    """Isovelocity stretch at *velocity* L0/s (see :func:`length_ramp`)."""
    return length_ramp(model, abs(velocity), **kw)


def shortening(model, velocity: float = 1.0, **kw) -> ProtocolResult:
    """Isovelocity shortening at *velocity* L0/s (see :func:`length_ramp`)."""
    return length_ramp(model, -abs(velocity), **kw)


# -- sweeps ------------------------------------------------------------------------

def force_length(model, activation: float = 1.0, lengths=None, hold: float = 0.5, frequency: float = 60.0,
                 dt: float = 1e-3, progress=None) -> ProtocolResult:
    """Steady isometric force at a set of fascicle lengths (L0).

    Each length is held for *hold* s at *activation* and once passive; the
    result's x is the final fascicle length, y the total force and passive the
    passive force (F0).  The time series are those of the last active hold.
    *progress(fraction)* is called after each length.
    """
    lengths = np.linspace(0.5, 1.7, 25) if lengths is None else np.asarray(lengths, float)
    t = _time(hold, dt)
    u = _smooth_step(t, 0.0, 0.05) * float(activation)
    f = np.full_like(t, float(frequency))
    xs, ys, ps = [], [], []
    warnings = []
    batch = _batch_runner(model)
    lm_all = np.array([np.full_like(t, optimal_length(model, float(lf))) for lf in lengths])
    chunk = max(1, int(math.ceil(len(lengths) / 5))) if progress is not None else len(lengths)
    done = 0
    last_lm = None
    while done < len(lengths):
        rows = lm_all[done:done + chunk]
        if batch is not None:
            inner, ub = model, u
            if isinstance(model, AdvisedModel):     # constant lengths: only the activation changes
                inner, ub = model.model, model.inputs(t, rows[0], u)[1]
            out = batch([inner] * len(rows), t, rows, ub, f, output="all")
            for k in range(len(rows)):
                xs.append(out["fascicle_length"][k, -1])
                ys.append(out["force_f0"][k, -1])
        else:
            for lm in rows:
                active = _run(model, "force-length", t, lm, u, f)
                xs.append(active.fascicle_length[-1])
                ys.append(active.force_f0[-1])
        for lm in rows:
            passive = _run(model, "force-length", t[:2], lm[:2], np.zeros(2), f[:2])
            ps.append(passive.force_f0[-1])
        done += len(rows)
        last_lm = rows[-1]
        if progress is not None:
            progress(done / len(lengths))
    # the time series of the last active hold (and its warnings)
    last = _run(model, "force-length", t, last_lm, u, f)
    warnings += last.warnings
    last.x, last.y, last.passive = np.array(xs), np.array(ys), np.array(ps)
    last.x_label, last.y_label = "fascicle length (L0)", "force (F0)"
    last.warnings = sorted(set(warnings))
    return last


def _batch_runner(model):
    """vm_core.model.simulate_batch when *model* is one of the simulator's
    fast-mode models (sweeps then run in one parallel compiled call)."""
    try:
        from .model import Model, simulate_batch
    except Exception:   # pragma: no cover
        return None
    if isinstance(model, AdvisedModel):
        model = model.model
    if isinstance(model, Model) and model.mode == "fast":
        return simulate_batch
    return None


def force_velocity(model, activation: float = 1.0, velocities=None, frequency: float = 60.0,
                   dt: float = 5e-4, progress=None) -> ProtocolResult:
    """Force at L0 during isovelocity ramps at each velocity (L0/s).

    x is the measured fascicle velocity where the fascicle crosses L0, y the
    force there (F0).  The time series are those of the last ramp.
    *progress(fraction)* is called after each velocity.
    """
    velocities = np.array([-4, -2, -1, -0.5, -0.25, 0.25, 0.5, 1, 2]) if velocities is None \
        else np.asarray(velocities, float)
    xs, ys = [], []
    last = None
    for j, v in enumerate(velocities):
        r = length_ramp(model, float(v), activation, excursion=0.3, settle=0.4, frequency=frequency, dt=dt)
        L = r.fascicle_length
        moving = r.time > 0.4
        cross = np.flatnonzero(moving[1:] & (np.sign(L[1:] - 1.0) != np.sign(L[:-1] - 1.0)))
        k = int(cross[0]) + 1 if len(cross) else int(np.argmin(np.abs(L - 1.0)))
        xs.append(r.fascicle_velocity[k])
        ys.append(r.force_f0[k])
        last = r
        if progress is not None:
            progress((j + 1) / len(velocities))
    order = np.argsort(xs)
    last.protocol = "force-velocity"
    last.x, last.y = np.array(xs)[order], np.array(ys)[order]
    last.x_label, last.y_label = "fascicle velocity (L0/s)", "force (F0)"
    return last


def run(model, protocol: str, **options) -> ProtocolResult:
    """Run protocol *protocol* (a key of :data:`PROTOCOLS`) with *options*."""
    funcs = {"twitch": twitch, "tetanus": tetanus, "activation-ramp": activation_ramp,
             "sine-activation": sine_activation, "stretch": stretch, "shortening": shortening,
             "force-length": force_length, "force-velocity": force_velocity}
    if protocol not in funcs:
        raise ValueError(f"unknown protocol {protocol!r}; choose one of {', '.join(funcs)}")
    return funcs[protocol](model, **options)


# -- settings of a test response (the previews' controls) ---------------------------

#: the settings each protocol takes, in :class:`ProtocolSettings`' names
SETTINGS = {
    "twitch": ("length", "frequency", "duration"),
    "tetanus": ("activation", "length", "frequency", "duration", "activation_exponent"),
    "activation-ramp": ("activation", "length", "frequency", "activation_exponent"),
    "sine-activation": ("activation", "length", "frequency", "duration", "activation_exponent"),
    "stretch": ("activation", "frequency", "smooth_length", "activation_exponent"),
    "shortening": ("activation", "frequency", "smooth_length", "activation_exponent"),
    "force-length": ("activation", "frequency", "activation_exponent"),
    "force-velocity": ("activation", "frequency", "smooth_length", "activation_exponent"),
}

#: length units of :class:`ProtocolSettings` (short labels): None means the
#: optimal length (the fascicle at L0), "Lpath" a fraction of Lpath
LENGTH_UNITS = {None: "optimal", "Lpath": "x Lpath", "cm": "cm"}

#: limits of the settings (inclusive), with their units
SETTING_LIMITS = {"activation": (0.0, 1.0, ""), "frequency": (0.0, 1000.0, "pps"),
                  "duration": (0.05, 60.0, "s")}
#: the manual's input advice (vm_core.preprocess): cut-off range offered, exponent range
ADVICE_LIMITS = {"smooth_length": (0.1, 499.0, "Hz"), "activation_exponent": (0.05, 1.0, "")}


@dataclass
class ProtocolSettings:
    """What the user sets for a test response; None keeps the protocol's default.

    Attributes
    ----------
    activation : float or None
        Activation (0..1): the level of a tetanus, the peak of a ramp or of
        the sine, the activation of the length ramps and sweeps.
    length : float or None
        Musculotendon length of the isometric protocols, in *length_unit*.
    length_unit : {"Lpath", "cm"} or None
        "Lpath": a fraction of the muscle's Lpath; "cm": centimetres; None:
        the optimal length (:func:`optimal_length`), *length* ignored.
    frequency : float or None, pps
        Stimulus rate (Intramuscular FES only; the natural strategies code
        their rate from the activation).
    duration : float or None, s
        Length of the trace (twitch, sine) or of the recording around the
        stimulus (tetanus: the stimulus ends 0.3 s before the end).
    smooth_length : float or None, Hz
        Cut-off of the length low-pass (:func:`vm_core.preprocess.smooth_length`),
        applied to the protocols whose length moves; None: off.
    activation_exponent : float or None
        Activation u replaced by u^X (:func:`vm_core.preprocess.activation_power`);
        None: off.
    """

    activation: float | None = None
    length: float | None = None
    length_unit: str | None = None
    frequency: float | None = None
    duration: float | None = None
    smooth_length: float | None = None
    activation_exponent: float | None = None

    def check(self) -> None:
        """Refuse a value outside its limits (ValueError naming the setting)."""
        for name, (lo, hi, unit) in SETTING_LIMITS.items():
            v = getattr(self, name)
            if v is None:
                continue
            if not (math.isfinite(v) and lo <= v <= hi):
                u = f" {unit}" if unit else ""
                raise ValueError(f"{name} {v:g}{u} is outside {lo:g}..{hi:g}{u}")
        from .errors import ValidationError
        from .preprocess import activation_power
        if self.smooth_length is not None and not (math.isfinite(self.smooth_length) and self.smooth_length > 0):
            raise ValueError(f"length smoothing {self.smooth_length:g} Hz must be > 0 (or off)")
        if self.activation_exponent is not None:
            try:
                activation_power(0.5, self.activation_exponent)
            except ValidationError as e:
                raise ValueError(str(e)) from None
        if self.length_unit not in LENGTH_UNITS:
            raise ValueError(f"length unit {self.length_unit!r}: use one of Lpath, cm or none")
        if self.length_unit is not None:
            if self.length is None or not math.isfinite(self.length) or self.length <= 0:
                raise ValueError(f"musculotendon length {self.length!r} {self.length_unit} must be > 0")

    def length_m(self, model) -> float | None:
        """The musculotendon length (m) these settings ask of *model*, or None
        (the optimal length)."""
        if self.length_unit is None:
            return None
        if self.length_unit == "Lpath":
            return float(self.length) * float(model.spec.muscle["Lpath"]) / 100.0
        return float(self.length) / 100.0

    def options(self, protocol: str, model) -> dict:
        """Keyword options of :func:`run` for *protocol* on *model*."""
        self.check()
        if protocol not in SETTINGS:
            raise ValueError(f"unknown protocol {protocol!r}; choose one of {', '.join(SETTINGS)}")
        takes = SETTINGS[protocol]
        kw = {}
        if "activation" in takes and self.activation is not None:
            if protocol == "activation-ramp":
                kw["peak"] = self.activation
            elif protocol == "sine-activation":
                kw["mean"] = kw["amplitude"] = self.activation / 2
            else:
                kw["activation"] = self.activation
        if "length" in takes and self.length_m(model) is not None:
            kw["length"] = self.length_m(model)
        if "frequency" in takes and self.frequency is not None:
            kw["frequency"] = self.frequency
        if "duration" in takes and self.duration is not None:
            kw["duration"] = self.duration
        return kw


def run_with_settings(model, protocol: str, settings: ProtocolSettings | None = None) -> ProtocolResult:
    """Run *protocol* on *model* with the user's *settings* (see
    :class:`ProtocolSettings`; settings a protocol does not take are ignored)."""
    settings = settings or ProtocolSettings()
    kw = settings.options(protocol, model)
    takes = SETTINGS[protocol]
    hz = settings.smooth_length if "smooth_length" in takes else None
    x = settings.activation_exponent if "activation_exponent" in takes else None
    if hz is not None or x is not None:
        model = AdvisedModel(model, hz, x)
    return run(model, protocol, **kw)
