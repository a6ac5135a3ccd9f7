"""The model's inputs (SPEC 1.5), checked once for the API, the CLI and the
exported model (the FMU's C code uses the same numbers).

- musculotendon length: finite and > 0 (m);
- activation: finite, clipped to [0, 1];
- stimulus frequency: finite and >= 0 (pps);
- a step (a ``step`` call, the gap between two input rows): finite, > 0 and
  at most :data:`MAX_STEP_S`; a run at most :data:`MAX_SPAN_S`; time strictly
  increasing;
- the fast mode's internal step ``hmax``: finite and > 0 (at most
  :data:`MAX_STEP_S`).

Every refusal is a :class:`~vm_core.model.spec.ModelError` (a ValueError)
naming the input, the sample and the rule.
"""
from __future__ import annotations

import math

import numpy as np

from .spec import ModelError

#: Longest step between two input samples (a ``step`` call, two CSV rows, an
#: FMU communication step), s.
MAX_STEP_S = 10.0
#: Shortest step, s: shorter ones are not representable next to the times
#: they separate and are refused (SPEC 1.5 asks > 0; this is its floor).
MIN_STEP_S = 1e-12
#: Longest run (last time minus first time; for ``step`` loops, since ``reset``), s.
MAX_SPAN_S = 1e5
#: Integrators of :class:`~vm_core.model.Model`.
MODES = ("fast", "reference")


def _num(name: str, value, where: str = "") -> float:
    try:
        x = float(value)
    except (TypeError, ValueError, OverflowError):
        raise ModelError(f"{name}{where} must be a number (got {value!r})") from None
    if not math.isfinite(x):
        raise ModelError(f"{name}{where} must be finite (got {value!r})")
    return x


def check_length(value, where: str = "") -> float:
    """Musculotendon length (m): finite and > 0."""
    x = _num("length", value, where)
    if not x > 0:
        raise ModelError(f"length{where} must be > 0 m (got {value!r})")
    return x


def clip_activation(value, where: str = "") -> float:
    """Activation: finite, clipped to [0, 1]."""
    x = _num("activation", value, where)
    return 0.0 if x < 0.0 else (1.0 if x > 1.0 else x)


def check_frequency(value, where: str = "") -> float:
    """Stimulus frequency (pps): finite and >= 0."""
    x = _num("frequency", value, where)
    if not x >= 0:
        raise ModelError(f"frequency{where} must be >= 0 pps (got {value!r})")
    return x


def check_step(dt, where: str = "") -> float:
    """A step (s): finite, at least MIN_STEP_S (> 0) and at most MAX_STEP_S."""
    x = _num("dt", dt, where)
    if not MIN_STEP_S <= x <= MAX_STEP_S:
        raise ModelError(f"a step{where} must be between {MIN_STEP_S:g} and {MAX_STEP_S:g} s (got {dt!r})")
    return x


def check_span(span, where: str = "") -> float:
    """The length of a run (s): at most MAX_SPAN_S."""
    if not span <= MAX_SPAN_S:
        raise ModelError(f"a run{where} may last at most {MAX_SPAN_S:g} s (got {span:g} s)")
    return span


def check_hmax(hmax) -> float:
    """The fast mode's internal step (s): finite, > 0, at most MAX_STEP_S."""
    x = _num("hmax", hmax)
    if not 0 < x <= MAX_STEP_S:
        raise ModelError(f"hmax must be > 0 and at most {MAX_STEP_S:g} s (got {hmax!r})")
    return x


def check_mode(mode) -> str:
    """'fast' or 'reference'."""
    if mode not in MODES:
        raise ModelError(f"mode must be 'fast' or 'reference' (got {mode!r})")
    return mode


def _as_vector(name: str, x) -> np.ndarray:
    try:
        a = np.asarray(x, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise ModelError(f"{name} must be an array of numbers") from None
    if a.ndim > 1 and a.size != max(a.shape):
        raise ModelError(f"{name} must be one-dimensional (got shape {a.shape})")
    return a.ravel()


def check_trace(time, length, activation, frequency=None, needs_frequency=False):
    """Check a whole input trace (SPEC 1.5).

    Returns
    -------
    time, length, activation, frequency : 1-D float arrays
        ``activation`` as given (clipping is the caller's, so that a result
        can report the clipped values); ``frequency`` zeros when None.
    """
    time = _as_vector("time", time)
    length = _as_vector("length", length)
    activation = _as_vector("activation", activation)
    n = time.shape[0]
    if n < 1:
        raise ModelError("empty input: at least one sample is needed")
    if length.shape[0] != n or activation.shape[0] != n:
        raise ModelError(f"time, length and activation must have equal lengths "
                         f"(got {n}, {length.shape[0]}, {activation.shape[0]})")
    if frequency is None:
        if needs_frequency:
            raise ModelError("intramuscular FES needs a stimulus frequency input (pps)")
        frequency = np.zeros(n)
    else:
        frequency = _as_vector("frequency", frequency)
        if frequency.shape[0] == 1 and n > 1:
            frequency = np.full(n, frequency[0])
        if frequency.shape[0] != n:
            raise ModelError("frequency must have the same length as time")
    for nm, arr in (("time", time), ("length", length), ("activation", activation),
                    ("frequency", frequency)):
        bad = ~np.isfinite(arr)
        if bad.any():
            k = int(np.flatnonzero(bad)[0])
            raise ModelError(f"{nm} is not finite at sample {k} (value {float(arr[k])!r}"
                             + (f", time {float(time[k])!r}" if nm != "time" else "") + ")")
    for nm, arr, rule, bad in (("length", length, "must be > 0 m", ~(length > 0)),
                               ("frequency", frequency, "must be >= 0 pps", ~(frequency >= 0))):
        if bad.any():
            k = int(np.flatnonzero(bad)[0])
            raise ModelError(f"{nm} {rule}: sample {k} (time {float(time[k])!r}) is {float(arr[k])!r}")
    if n > 1:
        d = np.diff(time)
        if (d <= 0).any():
            k = int(np.flatnonzero(d <= 0)[0]) + 1
            raise ModelError(f"time must be strictly increasing: sample {k} "
                             f"(t = {float(time[k])!r}) does not follow t = {float(time[k - 1])!r}")
        if (d < MIN_STEP_S).any():
            k = int(np.flatnonzero(d < MIN_STEP_S)[0]) + 1
            raise ModelError(f"a step must be at least {MIN_STEP_S:g} s: sample {k} (t = {float(time[k])!r}) "
                             f"follows t = {float(time[k - 1])!r}")
        if (d > MAX_STEP_S).any():
            k = int(np.flatnonzero(d > MAX_STEP_S)[0]) + 1
            raise ModelError(f"a step may be at most {MAX_STEP_S:g} s: sample {k} (t = {float(time[k])!r}) "
                             f"is {d[k - 1]:g} s after t = {float(time[k - 1])!r}")
        check_span(float(time[-1] - time[0]), f" (time {float(time[0])!r} to {float(time[-1])!r})")
    return time, length, activation, frequency
