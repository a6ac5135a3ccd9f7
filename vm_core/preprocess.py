"""The manual's input advice as functions (SPEC 8): used by ``virtual-muscle
simulate --smooth-length`` / ``--activation-exponent`` and by the apps'
preview settings, so that there is one implementation.

- :func:`smooth_length`: a zero-phase 2nd-order Butterworth low-pass of a
  musculotendon length trace.  A length trace recorded with a coarse
  resolution steps between levels; between rows the simulator interpolates
  linearly, so each step is a burst of velocity that the force-velocity
  curve turns into a force spike (the manual advises filtering kinematic
  data before simulating).
- :func:`activation_power`: u -> u^X with 0 < X <= 1.  With few units per
  fiber type the mean firing frequency rises more steeply than linearly with
  the activation; the manual's Appendix C suggests X = 1/2 (1/3 below 5 units
  per type) to make the force closer to linear in the command.

>>> import numpy as np
>>> activation_power(np.array([0.0, 0.25, 1.0]), 0.5)
array([0. , 0.5, 1. ])
"""
from __future__ import annotations

import math

import numpy as np

from .errors import ValidationError

#: Relative tolerance on the row spacing that --smooth-length accepts as even.
EVEN_SPACING_RTOL = 1e-6


def _positive(field: str, value) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError, OverflowError):
        raise ValidationError("input advice", field, value, "must be a number") from None
    if not (math.isfinite(x) and x > 0):
        raise ValidationError("input advice", field, value, "must be a finite number > 0")
    return x


def smooth_length(time, length, cutoff_hz) -> np.ndarray:
    """Zero-phase 2nd-order Butterworth low-pass of *length* (scipy's
    ``sosfiltfilt``: the filter runs forward and backward, so the trace is
    not delayed).

    Parameters
    ----------
    time : array
        Sample times (s); must be evenly spaced.
    length : array
        The musculotendon length at those times (any unit).
    cutoff_hz : float
        Cut-off frequency, > 0 and below half the row rate.

    Raises
    ------
    ValidationError
        Rows not evenly spaced, a cut-off out of range, or too few rows for
        the filter's edge padding.
    """
    from scipy.signal import butter, sosfiltfilt
    fc = _positive("smoothing cut-off (Hz)", cutoff_hz)
    t = np.asarray(time, dtype=float).ravel()
    x = np.asarray(length, dtype=float).ravel()
    if t.shape != x.shape:
        raise ValidationError("input advice", "length", f"{x.size} values", f"must match the {t.size} times")
    if t.size < 2:
        raise ValidationError("input advice", "rows", t.size, "smoothing needs at least two rows")
    d = np.diff(t)
    step = (t[-1] - t[0]) / (t.size - 1)
    if not (step > 0 and np.all(np.abs(d - step) <= EVEN_SPACING_RTOL * step)):
        k = int(np.argmax(np.abs(d - step)))
        raise ValidationError("input advice", "time", f"row {k + 2}",
                              f"--smooth-length needs evenly spaced rows (step {d[k]:g} s, mean {step:g} s)")
    nyquist = 0.5 / step
    if not fc < nyquist:
        raise ValidationError("input advice", "smoothing cut-off (Hz)", cutoff_hz,
                              f"must be below half the row rate ({nyquist:g} Hz)")
    sos = butter(2, fc, btype="low", fs=1.0 / step, output="sos")
    padlen = 3 * (2 * len(sos) + 1)
    if t.size <= padlen:
        raise ValidationError("input advice", "rows", t.size, f"smoothing needs more than {padlen} rows")
    return sosfiltfilt(sos, x)


def activation_power(activation, exponent) -> np.ndarray:
    """Activation u replaced by u^X, after clipping u to [0, 1]; 0 < X <= 1."""
    x = _positive("activation exponent", exponent)
    if not x <= 1:
        raise ValidationError("input advice", "activation exponent", exponent, "must satisfy 0 < X <= 1")
    u = np.clip(np.asarray(activation, dtype=float), 0.0, 1.0)
    return u ** x
